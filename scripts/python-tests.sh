#!/usr/bin/env bash
# The Python package as a user gets it: build the `choreo` wheel with maturin, install it in a
# fresh virtual environment with the test dependencies, run pytest on crates/choreo-py/tests
# and, when it exists, execute examples/quickstart.ipynb (nbclient; any cell that raises fails).
#
# Environment: CHOREO_BIN (the `choreo` binary, default <target>/release/choreo), CHOREO_PY_VENV (default ~/.cache/choreo/python-tests-venv, recreated each run),
# PYTHON (the interpreter to build the venv from, default python3, >= 3.11), CHOREO_DATA (the
# shared data, default <repo>/../shared/data), CARGO_TARGET_DIR (as for cargo).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
crate="$root/crates/choreo-py"
venv=${CHOREO_PY_VENV:-$HOME/.cache/choreo/python-tests-venv}
python=${PYTHON:-python3}
export CHOREO_DATA=${CHOREO_DATA:-$root/../shared/data}
# The CLI, for the tests that compare it with Python (built by `cargo test --release` first).
export CHOREO_BIN=${CHOREO_BIN:-${CARGO_TARGET_DIR:-$root/target}/release/choreo}

echo "== fresh venv at $venv"
rm -rf "$venv"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$crate/requirements-test.txt"

echo "== maturin build --release"
wheels=$(mktemp -d)
trap 'rm -rf "$wheels"' EXIT
"$venv/bin/maturin" build --release --manifest-path "$crate/Cargo.toml" \
    --interpreter "$venv/bin/python" --out "$wheels"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "$wheels"/choreo-*.whl

echo "== pytest crates/choreo-py/tests"
# From outside the source tree, so that `import choreo` is the installed wheel.
(cd "$venv" && "$venv/bin/python" -m pytest "$crate/tests" -q -rs)

notebook="$root/examples/quickstart.ipynb"
if [[ -f "$notebook" ]]; then
    echo "== execute $notebook"
    (cd "$root/examples" && "$venv/bin/python" - "$notebook" <<'PY'
import sys

import nbclient
import nbformat

path = sys.argv[1]
notebook = nbformat.read(path, as_version=4)
stored = [cell for cell in notebook.cells if cell.get("outputs")]
if stored:
    sys.exit(f"{path}: {len(stored)} cells have stored outputs; clear them before committing")
nbclient.NotebookClient(notebook, timeout=1200, kernel_name="python3").execute()
print(f"{path}: {len(notebook.cells)} cells executed")
PY
    )
fi

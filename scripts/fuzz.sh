#!/usr/bin/env bash
# Runs the cargo-fuzz targets under fuzz/ one after the other, each for SECONDS (default 600)
# with one libFuzzer worker, and prints a summary per target: executions, executions per
# second, coverage (libFuzzer's `cov:` edges and `ft:` features), corpus size, peak memory
# and whether it crashed.
#
#   scripts/fuzz.sh [-t SECONDS] [--no-shared] [--grow] [TARGET...]
#
# Targets (default all): bvh_parse_write, audio_decode_features, dataset_manifest,
# model_files, model_library.
#
# Corpora. libFuzzer reads every corpus folder it is given and writes the inputs it finds to
# the first one. The seeds in fuzz/corpus/<target>/ are hand-made (fuzz/make_seeds.py);
# the shared data ($CHOREO_DATA: bvh/ for the BVH target, dance-with-melody/ for the audio
# target) is passed as further read-only corpora, so the runs are seeded from the real files
# without copying them. New inputs go to a work folder outside the repository
# ($FUZZ_WORK/<target>, default $CARGO_TARGET_DIR/fuzz-work): inputs mutated from the shared
# files are pieces of third-party data and must never land in the repository.
#   --no-shared  leave the shared data out.
#   --grow       write new inputs to fuzz/corpus/<target>/ itself (implies --no-shared), to
#                grow the committed seeds; minimise them afterwards with `cargo fuzz cmin`.
#
# A crash (or timeout, or out-of-memory input) is saved under fuzz/artifacts/<target>/,
# where crates/*/tests/fuzz_replay.rs replays it in every `cargo test`; the script then
# exits with status 1.
#
# Environment: FUZZ_SECONDS (as -t), FUZZ_TOOLCHAIN (e.g. `nightly`; default: rustup's
# default; the targets build on stable, since they use no sanitizer), CARGO_TARGET_DIR
# (default fuzz/target), CHOREO_DATA (default <repo>/../shared/data), FUZZ_WORK, and
# FUZZ_ARGS (extra libFuzzer flags).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

seconds=${FUZZ_SECONDS:-600}
shared=1
grow=0
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    -t) seconds=$2; shift 2 ;;
    --no-shared) shared=0; shift ;;
    --grow) grow=1; shared=0; shift ;;
    -h | --help) sed -n '2,/^set -e/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    -*) echo "unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(bvh_parse_write audio_decode_features dataset_manifest model_files model_library)

export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/fuzz/target}
data=${CHOREO_DATA:-$root/../shared/data}
work=${FUZZ_WORK:-$CARGO_TARGET_DIR/fuzz-work}
toolchain=()
[ -z "${FUZZ_TOOLCHAIN:-}" ] || toolchain=("+$FUZZ_TOOLCHAIN")

if ! cargo "${toolchain[@]}" fuzz --version >/dev/null 2>&1; then
  echo "cargo-fuzz is not installed: cargo install cargo-fuzz --locked" >&2
  exit 2
fi

# Debug assertions and overflow checks come from fuzz/Cargo.toml's release profile.
build=(cargo "${toolchain[@]}" fuzz build --fuzz-dir fuzz --sanitizer none)
echo "== ${build[*]}"
for target in "${targets[@]}"; do "${build[@]}" "$target"; done

mkdir -p "$work"
summary=()
crashed=0
for target in "${targets[@]}"; do
  extra=()
  case "$target" in
    bvh_parse_write) max_len=65536; [ $shared = 0 ] || extra=("$data/bvh") ;;
    audio_decode_features) max_len=16384; [ $shared = 0 ] || extra=("$data/dance-with-melody") ;;
    dataset_manifest | model_files) max_len=4096 ;;
    # A small library's three files: 4 to 6 KB.
    model_library) max_len=16384 ;;
    *) echo "unknown target $target" >&2; exit 2 ;;
  esac
  if [ ${#extra[@]} -gt 0 ] && [ ! -d "${extra[0]}" ]; then
    echo "note: ${extra[0]} is absent: the run uses the repository's seeds only"
    extra=()
  fi
  seeds="fuzz/corpus/$target"
  artifacts="fuzz/artifacts/$target"
  mkdir -p "$artifacts"
  if [ $grow = 1 ]; then
    corpora=("$seeds")
  else
    rm -rf "${work:?}/$target"
    mkdir -p "$work/$target"
    corpora=("$work/$target" "$seeds" "${extra[@]}")
  fi
  log="$work/$target.log"
  echo "== $target: $seconds s, corpora ${corpora[*]} (log $log)"
  set +e
  # shellcheck disable=SC2086 # FUZZ_ARGS is a list of flags
  cargo "${toolchain[@]}" fuzz run --fuzz-dir fuzz --sanitizer none "$target" "${corpora[@]}" -- \
    -max_total_time="$seconds" -max_len="$max_len" -timeout=60 -rss_limit_mb=4096 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" ${FUZZ_ARGS:-} >"$log" 2>&1
  status=$?
  set -e
  final=$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)
  stat() { sed -n "s/^stat::$1: *//p" "$log" | tail -n 1; }
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$final")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$final")
  corp=$(sed -n 's/.* corp: \([^ ]*\).*/\1/p' <<<"$final")
  result=ok
  if [ $status != 0 ]; then
    result="FAILED (status $status; see $log and $artifacts/)"
    crashed=1
    grep -E 'panicked at|^SUMMARY|Test unit written to' "$log" | head -n 5 || true
  fi
  summary+=("$(printf '%-22s execs %-10s exec/s %-7s cov %-6s ft %-7s corpus %-12s rss %s MB  %s' \
    "$target" "$(stat number_of_executed_units)" "$(stat average_exec_per_sec)" \
    "${cov:-?}" "${ft:-?}" "${corp:-?}" "$(stat peak_rss_mb)" "$result")")
done

echo
echo "== summary ($seconds s per target)"
printf '%s\n' "${summary[@]}"
exit $crashed

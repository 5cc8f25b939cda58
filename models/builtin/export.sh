#!/bin/sh
# Copies the MODEL snapshot of a trained model directory into models/builtin/ (without the
# optimizer state, which generation does not need), so that the binary embeds it.
# Usage: sh models/builtin/export.sh MODEL_DIR
set -e
src="$1/snapshots/$(cat "$1/MODEL")"
dst=$(dirname "$0")
rm -rf "$dst/snapshots"
mkdir -p "$dst/snapshots/builtin"
for f in config.toml normaliser.json skeleton.bvh weights.bpk progress.json; do
  cp "$src/$f" "$dst/snapshots/builtin/"
done
python3 -c "
import json, sys
m = json.load(open(sys.argv[1])); m['files'].pop('optimizer.bpk', None)
json.dump(m, open(sys.argv[2], 'w'), indent=2)" "$src/manifest.json" "$dst/snapshots/builtin/manifest.json"
printf 'builtin\n' > "$dst/MODEL"
cp "$1/loss_history.csv" "$1/loss_curve.png" "$dst/"

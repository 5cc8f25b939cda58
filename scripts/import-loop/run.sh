#!/usr/bin/env bash
# The import loop of issue 23, as measured for its report: the Dance-with-Melody data as choreo
# imports it; its 32 dances put on skeleton (a) of crates/retarget/tests/data/README.md (the
# shared Mixamo rig in A-pose with other proportions, written by skeleton_a.py) as NAME.bvh +
# NAME.mp3 (a link to the song) + NAME.toml (the original's style, offset and split); that
# folder imported back with `choreo dataset import bvh`; both data sets trained and evaluated
# on their validation songs at seeds 0..SEEDS-1 (the default's FID on 4 songs moves by 20-40 %
# from one seed to the next, so one seed cannot show a 10 % agreement).
#
#   bash scripts/import-loop/run.sh WORK_DIR [SEEDS]      (CHOREO: the binary, default choreo)
#
# Writes WORK_DIR/eval-{orig,imported}-seed*.txt; prints the default row's speed, spread, BAS
# and FID, per seed and as means.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
work=$1
seeds=${2:-8}
choreo=${CHOREO:-choreo}
data=${CHOREO_DATA:-$here/../../../shared/data}
mkdir -p "$work"
cd "$work"
python3 "$here/skeleton_a.py" "$data/bvh/misc/freebvh.bvh" skeleton_a.bvh
[[ -f orig/dataset.toml ]] || "$choreo" dataset import dance-with-melody "$data/dance-with-melody" orig > orig.log
rm -rf pairs imported && mkdir pairs
CHOREO="$choreo" python3 - <<'PY'
import os, subprocess, tomllib
for p in tomllib.load(open("orig/dataset.toml", "rb"))["pair"]:
    name = p["motion"][:-4]
    subprocess.run([os.environ["CHOREO"], "retarget", f"orig/{p['motion']}", "--onto", "skeleton_a.bvh",
                    "-o", f"pairs/{name}.bvh"], check=True, capture_output=True)
    os.symlink(p["audio"], f"pairs/{name}.mp3")
    with open(f"pairs/{name}.toml", "w") as out:
        out.write(f'style = "{p["style"]}"\noffset_s = {p["audio_offset_s"]}\nsplit = "{p["split"]}"\n')
PY
"$choreo" dataset import bvh pairs imported > imported.log
for d in orig imported; do
    [[ -d model-$d ]] || "$choreo" train $d -o model-$d > train-$d.log
    for ((s = 0; s < seeds; s++)); do
        "$choreo" eval $d --model model-$d --no-stretch --seed $s > eval-$d-seed$s.txt
    done
done
python3 "$here/summary.py" . "$seeds"

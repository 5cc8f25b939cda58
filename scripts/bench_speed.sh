#!/usr/bin/env bash
# Issue 27's whole-process figures on this machine: `choreo dance` of a 3-minute MP3 (median
# of 5, peak memory) with its stage breakdown, and `choreo train` of the shared data listed 1,
# 4 and 16 times (time, peak memory). A benchmark, not a test: it prints a table.
#
#     scripts/bench_speed.sh [CHOREO_BINARY] [BASELINE_BINARY]
#
# With a second binary (e.g. an older build) its figures are printed beside, from the same run,
# so that a ratio means something on a shared machine. TIMES="1 4" skips the 16x data set
# (about 2 minutes on two cores). Needs ffmpeg (with libmp3lame) and GNU time.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
choreo=${1:-$target/release/choreo}
baseline=${2:-}
times=${TIMES:-1 4 16}
data=${CHOREO_DATA:-$root/../shared/data}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v ffmpeg >/dev/null || { echo "needs ffmpeg" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "needs GNU time (/usr/bin/time)" >&2; exit 1; }
name() { [ "$1" = "$choreo" ] && echo choreo || echo baseline; }

# A 3-minute MP3 (181 s, 44.1 kHz stereo, 192 kb/s) from a shared song, looped.
song=$work/song-181s.mp3
ffmpeg -v error -stream_loop -1 -i "$data/dance-with-melody/DANCE_W_3/audio.mp3" -t 181 \
  -ar 44100 -ac 2 -c:a libmp3lame -b:a 192k "$song"

echo "choreo dance of a 181-s MP3, 5 runs:"
printf '  %-10s %12s %12s\n' binary "median s" "peak MB"
for bin in "$choreo" $baseline; do
  for run in 1 2 3 4 5; do
    /usr/bin/time -f '%e %M' -a -o "$work/dance-$(name "$bin")" \
      "$bin" dance "$song" -o "$work/dance.bvh" >/dev/null 2>&1
  done
  sort -n "$work/dance-$(name "$bin")" | awk -v n="$(name "$bin")" \
    'NR == 3 { s = $1 } { if ($2 > m) m = $2 } END { printf "  %-10s %12.2f %12.0f\n", n, s, m / 1024 }'
done
breakdown=$target/release/examples/dance_breakdown
if [ -x "$breakdown" ]; then
  "$breakdown" "$song" 5 | sed 's/^/  /'
else
  echo "  (no stage breakdown: cargo build --release -p choreo-model --example dance_breakdown)"
fi

# The shared data imported once; the pairs listed 4 and 16 times (the motions shared).
"$choreo" dataset import dance-with-melody "$data/dance-with-melody" "$work/dwm" >/dev/null
growth=$target/release/examples/graph_growth
if [ -x "$growth" ]; then
  echo "the transition graph alone (build_graph, median of 3) of the units listed N times:"
  "$growth" "$work/dwm" $times | sed 's/^/  /'
else
  echo "  (no graph growth: cargo build --release --workspace --examples)"
fi
python3 - "$work" $times <<'EOF'
import pathlib, sys
work = pathlib.Path(sys.argv[1])
text = (work / "dwm" / "dataset.toml").read_text()
head, *pairs = text.split("[[pair]]")
for times in map(int, sys.argv[2:]):
    folder = work / f"dwm-x{times}"
    folder.mkdir()
    body = "".join("[[pair]]" + p for _ in range(times) for p in pairs)
    (folder / "dataset.toml").write_text(head + body.replace('motion = "', 'motion = "../dwm/'))
EOF
echo "choreo train (the choreography library) of the shared data listed N times:"
printf '  %-10s %-6s %10s %12s\n' binary N seconds "peak MB"
for n in $times; do
  for bin in "$choreo" $baseline; do
    rm -rf "$work/model"
    /usr/bin/time -f '%e %M' -o "$work/time" "$bin" train "$work/dwm-x$n" -o "$work/model" >/dev/null 2>&1
    read -r seconds kb <"$work/time"
    printf '  %-10s %-6s %10.1f %12.0f\n' "$(name "$bin")" "$n" "$seconds" "$((kb / 1024))"
  done
done

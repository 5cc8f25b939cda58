#!/usr/bin/env bash
# Peak memory and time of `choreo dance` on a long song (issue 29: a 2-hour mix within 500 MB,
# in time linear in its length): one song of the shared data looped to 30, 60 and 120 minutes
# as 44.1 kHz stereo 16-bit WAV (the kind of file a DJ mix is), danced by the built-in model,
# measured by GNU time's maximum resident set size. A benchmark, not a test: it prints a table.
#
#     scripts/bench_long_song.sh [CHOREO_BINARY] [BASELINE_BINARY]
#
# With a second binary (e.g. an older build) its figures are printed beside, from the same run.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
choreo=${1:-${CARGO_TARGET_DIR:-$root/target}/release/choreo}
baseline=${2:-}
data=${CHOREO_DATA:-$root/../shared/data}
song=$data/dance-with-melody/DANCE_W_3/audio.mp3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v ffmpeg >/dev/null || { echo "needs ffmpeg" >&2; exit 1; }
[ -x /usr/bin/time ] || { echo "needs GNU time (/usr/bin/time)" >&2; exit 1; }
printf '%-10s %-8s %12s %10s\n' binary minutes "peak MB" seconds
for minutes in 30 60 120; do
  wav=$work/long-$minutes.wav
  ffmpeg -v error -stream_loop -1 -i "$song" -t $((minutes * 60)) -ar 44100 -ac 2 -c:a pcm_s16le "$wav"
  for bin in "$choreo" $baseline; do
    /usr/bin/time -f '%M %e' -o "$work/time" "$bin" dance "$wav" -o "$work/dance.bvh" >/dev/null 2>&1
    read -r kb seconds <"$work/time"
    name=$([ "$bin" = "$choreo" ] && echo choreo || echo baseline)
    printf '%-10s %-8s %12.0f %10.1f\n' "$name" "$minutes" "$((kb / 1024))" "$seconds"
  done
  rm -f "$wav"
done

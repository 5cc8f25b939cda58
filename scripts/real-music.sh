#!/usr/bin/env bash
# Builds the real-music beat test set: free game and demo music from Debian's packages (rock
# and metal from Frets on Fire's song packs, game soundtracks from Extreme Tux Racer, tracker
# modules from Pingus and Frozen Bubble), the first 120 s of each as a 22 050 Hz mono WAV in
# OUT_DIR, with SOURCES.txt naming each file's package and licence. Nothing of it is committed:
# the tests read it from CHOREO_REAL_MUSIC (which .ci/run sets) and score the analysis against
# reference trackers run on the same files (scripts/beat_references.py).
#
#     scripts/real-music.sh OUT_DIR
set -euo pipefail
out=${1:?usage: real-music.sh OUT_DIR}
# Already built: every song SOURCES.txt lists is there.
all_there() {
  [ -s "$out/SOURCES.txt" ] || return 1
  while read -r wav _; do [ -s "$out/$wav" ] || return 1; done <"$out/SOURCES.txt"
}
if all_there; then
  echo "real-music.sh: $(wc -l <"$out/SOURCES.txt") songs in $out (already built)"
  exit 0
fi
mkdir -p "$out/debs"
packages=(fretsonfire-songs-muldjord fretsonfire-songs-sectoid extremetuxracer-data pingus-data fb-music-high)
(
  cd "$out/debs"
  for p in "${packages[@]}"; do
    ls "${p}"_*.deb >/dev/null 2>&1 || apt-get download -q "$p" 2>/dev/null || {
      apt-get update -qq && apt-get download -q "$p"
    }
  done
)
tree="$out/debs/tree"
rm -rf "$tree"
mkdir -p "$tree"
for deb in "$out"/debs/*.deb; do dpkg-deb -x "$deb" "$tree"; done
command -v ffmpeg >/dev/null || { echo "real-music.sh: needs ffmpeg" >&2; exit 1; }

convert() { # NAME INPUT [INPUT2]: the mix of the inputs, first 120 s, 22 050 Hz mono
  local name=$1 target="$out/$1.wav"
  shift
  [ -s "$target" ] && return
  if [ $# -eq 2 ]; then
    ffmpeg -v error -y -i "$1" -i "$2" -filter_complex amix=inputs=2:normalize=0 \
      -t 120 -ac 1 -ar 22050 "$target.tmp.wav"
  else
    ffmpeg -v error -y -i "$1" -t 120 -ac 1 -ar 22050 "$target.tmp.wav"
  fi
  mv "$target.tmp.wav" "$target"
}

sources="$out/SOURCES.txt.tmp"
: >"$sources"
songs="$tree/usr/share/games/fretsonfire/data/songs"
for dir in "$songs"/muldjord/* "$songs"/sectoid/*; do
  [ -f "$dir/song.ogg" ] || continue
  name="fof-$(basename "$dir" | tr ' A-Z' '_a-z')"
  convert "$name" "$dir/song.ogg" "$dir/guitar.ogg"
  pack=$(basename "$(dirname "$dir")")
  licence=$([ "$pack" = muldjord ] && echo "CC BY-SA 3.0" || echo "MIT-style (see the package's copyright)")
  echo "$name.wav fretsonfire-songs-$pack $licence" >>"$sources"
done
for f in credits1-cp freezingpoint options1-jt race1-jt start1-jt calmrace-ks spunkyrace-ks; do
  convert "etr-$f" "$tree/usr/share/games/etr/music/$f.ogg"
  echo "etr-$f.wav extremetuxracer-data GPL-2+" >>"$sources"
done
for f in "$tree"/usr/share/games/pingus/data/music/*.{it,s3m}; do
  [ -f "$f" ] || continue
  name="pingus-$(basename "${f%.*}" | tr 'A-Z' 'a-z')"
  convert "$name" "$f"
  echo "$name.wav pingus-data GPL-3+" >>"$sources"
done
convert frozen-bubble-mainzik "$tree/usr/share/games/frozen-bubble/snd/frozen-mainzik-2p.xm"
echo "frozen-bubble-mainzik.wav fb-music-high GPL-2+" >>"$sources"
# Loops and jingles shorter than 30 s are no song to track.
for wav in "$out"/*.wav; do
  frames=$(($(stat -c %s "$wav") / 2))
  if [ "$frames" -lt $((30 * 22050)) ]; then
    rm -f "$wav"
    grep -v "^$(basename "$wav") " "$sources" >"$sources.keep" || true
    mv "$sources.keep" "$sources"
  fi
done
mv "$sources" "$out/SOURCES.txt"
rm -rf "$tree"
echo "real-music.sh: $(ls "$out"/*.wav | wc -l) songs in $out"

#!/usr/bin/env python3
"""Can the music alone tell a rumba from a cha-cha (issue 28's open floor, DANCE_R_7)?

For every 4/4 song of Dance-with-Melody (cha-cha, rumba, tango) this computes what ballroom
genre classifiers use (Dixon et al. 2004, "Towards characterisation of music via rhythmic
patterns"): the tempo, and the bar's rhythm pattern, i.e. the mean spectral flux at each
sixteenth of the bar (choreo's own beat and downbeat grid, `choreo beats --json`) in three
bands (below 200 Hz, 200 Hz-2 kHz, above 2 kHz), each band normalised to sum 1. It then asks,
leave one song out over the training split's songs only, whether the nearest other song
(Euclidean, on the pattern, the log tempo, or both) has the same style; and, last, which
training songs lie nearest to each validation song. Nothing here is tuned: one feature set, one
distance, run once.

Usage: CHOREO_DATA=../shared/data python scripts/style_from_music_study.py [--choreo BIN]
Needs librosa (requirements-dev.txt).
"""

import argparse
import json
import os
import subprocess
from pathlib import Path

import librosa
import numpy as np

TRAIN = ["DANCE_C_2", "DANCE_C_4", "DANCE_C_6", "DANCE_R_2", "DANCE_R_3", "DANCE_R_4",
         "DANCE_R_5", "DANCE_T_5"]
VALIDATION = ["DANCE_C_7", "DANCE_R_7"]
STYLE = {"C": "cha-cha", "R": "rumba", "T": "tango"}
BANDS_HZ = [(0, 200), (200, 2000), (2000, 1e9)]
STEPS_PER_BEAT = 4


def style(song):
    return STYLE[song.split("_")[1]]


def describe(song, data, choreo):
    audio = data / "dance-with-melody" / song / "audio.mp3"
    beats = json.loads(subprocess.run([choreo, "beats", "--json", str(audio)], check=True,
                                      capture_output=True, text=True).stdout)
    y, sr = librosa.load(audio, sr=22050, mono=True)
    hop = 256
    spectrum = np.abs(librosa.stft(y, n_fft=1024, hop_length=hop))
    freqs = librosa.fft_frequencies(sr=sr, n_fft=1024)
    times = librosa.frames_to_time(np.arange(spectrum.shape[1]), sr=sr, hop_length=hop)
    flux = []
    for low, high in BANDS_HZ:
        band = np.log1p(100 * spectrum[(freqs >= low) & (freqs < high)])
        flux.append(np.concatenate([[0], np.maximum(0, np.diff(band, axis=1)).sum(0)]))
    per_bar = beats["beats_per_bar"]
    beat_times = np.array(beats["beat_times"])
    downbeats = np.array(beats["downbeat_times"])
    bars = []
    for start, end in zip(downbeats[:-1], downbeats[1:]):
        inside = list(beat_times[(beat_times >= start - 1e-6) & (beat_times < end - 1e-6)])
        if len(inside) != per_bar:
            continue
        inside.append(end)
        edges = [inside[k] + (inside[k + 1] - inside[k]) * j / STEPS_PER_BEAT
                 for k in range(per_bar) for j in range(STEPS_PER_BEAT)] + [end]
        bars.append([band[(times >= a) & (times < b)].max(initial=0.0)
                     for band in flux for a, b in zip(edges[:-1], edges[1:])])
    pattern = np.array(bars).mean(0).reshape(len(BANDS_HZ), -1)
    pattern = pattern / pattern.sum(1, keepdims=True)
    return {"tempo": beats["tempo_bpm"], "pattern": pattern.ravel(), "bars": len(bars)}


def features(d, kind):
    tempo = np.array([np.log2(d["tempo"])])
    return {"pattern": d["pattern"], "tempo": tempo,
            "both": np.concatenate([d["pattern"], tempo])}[kind]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    root = Path(__file__).resolve().parent.parent
    parser.add_argument("--choreo", default=str(root / "target/release/choreo"))
    args = parser.parse_args()
    data = Path(os.environ.get("CHOREO_DATA", root.parent / "shared/data"))
    described = {song: describe(song, data, args.choreo) for song in TRAIN + VALIDATION}
    for song, d in described.items():
        print(f"{song:10} {style(song):8} {d['tempo']:6.1f} bpm, {d['bars']} bars")
    for kind in ["pattern", "tempo", "both"]:
        right = 0
        print(f"\nleave one training song out, nearest by {kind}:")
        for song in TRAIN:
            others = [o for o in TRAIN if o != song]
            nearest = min(others, key=lambda o: np.linalg.norm(
                features(described[song], kind) - features(described[o], kind)))
            right += style(nearest) == style(song)
            print(f"  {song:10} {style(song):8} -> {nearest} ({style(nearest)})")
        print(f"  right: {right} of {len(TRAIN)}")
    print("\nvalidation songs, nearest training songs by pattern and tempo:")
    for song in VALIDATION:
        ranked = sorted(TRAIN, key=lambda o: np.linalg.norm(
            features(described[song], "both") - features(described[o], "both")))
        print(f"  {song:10} {style(song):8} -> " + ", ".join(
            f"{o} ({style(o)})" for o in ranked[:3]))


if __name__ == "__main__":
    main()

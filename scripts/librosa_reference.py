#!/usr/bin/env python3
"""Reference values from librosa for the audio-features tests (issue 7).

For each song given, writes into OUT/<song name>/ (the song name is its folder's name):
  y16.npy          librosa.load(path, sr=16000): the 16 kHz mono signal
  stft755.npy      the thesis features of y16 (design section 3), shape (frames, 755)
  y22.npy          librosa.load(path): the 22 050 Hz mono signal (librosa's default rate)
  onset22.npy      librosa.onset.onset_strength(y=y22, sr=22050, aggregate=np.median)
  beats.json       librosa.beat.beat_track(y=y22, sr=22050): {"tempo": bpm, "times": [s ...]}
  stretch_R.npy    librosa.effects.time_stretch(y16, rate=R) for R in 0.8, 1.2

Usage: librosa_reference.py OUT SONG.mp3 [SONG.mp3 ...]
Never write audio into the repository: OUT is a temporary or target folder.
"""

import json
import pathlib
import sys

import librosa
import numpy as np

SAMPLE_RATE = 16_000
FPS = 26
N_FFT = 300
HOP = 150
STRETCH_RATES = (0.8, 1.2)


def stft755(y, sr=SAMPLE_RATE, fps=FPS, n_fft=N_FFT, hop_length=HOP):
    """Design section 3: slice i starts at floor(i * sr / fps), is floor(sr / fps) long, zero
    padded past the end; |librosa.stft(slice)| flattened bin-major (numpy reshape(-1))."""
    slice_len = sr // fps
    frames = -(-len(y) * fps // sr)  # ceil(len * fps / sr)
    padded = np.concatenate([y, np.zeros(slice_len, dtype=y.dtype)])
    starts = np.arange(frames) * sr // fps
    slices = padded[starts[:, None] + np.arange(slice_len)[None, :]]
    # librosa.stft works on the last axis: (frames, slice_len) -> (frames, bins, stft_frames)
    spectra = np.abs(librosa.stft(slices, n_fft=n_fft, hop_length=hop_length))
    return spectra.reshape(frames, -1).astype(np.float32)


def write_song(out_root, path):
    path = pathlib.Path(path)
    out = out_root / path.parent.name
    out.mkdir(parents=True, exist_ok=True)

    y16, _ = librosa.load(path, sr=SAMPLE_RATE)
    np.save(out / "y16.npy", y16)
    np.save(out / "stft755.npy", stft755(y16))

    y22, sr22 = librosa.load(path)
    np.save(out / "y22.npy", y22)
    np.save(
        out / "onset22.npy",
        librosa.onset.onset_strength(y=y22, sr=sr22, aggregate=np.median),
    )
    tempo, beat_times = librosa.beat.beat_track(y=y22, sr=sr22, units="time")
    beats = {"tempo": float(np.atleast_1d(tempo)[0]), "times": [float(t) for t in beat_times]}
    (out / "beats.json").write_text(json.dumps(beats))

    for rate in STRETCH_RATES:
        np.save(out / f"stretch_{rate}.npy", librosa.effects.time_stretch(y16, rate=rate))


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out_root = pathlib.Path(argv[1])
    for song in argv[2:]:
        write_song(out_root, song)
        print(f"wrote {out_root / pathlib.Path(song).parent.name}", flush=True)


if __name__ == "__main__":
    main(sys.argv)

#!/usr/bin/env python3
"""Speed of `stft755` from DANCE_W_3/audio.mp3 (204 s): choreo against librosa, in one go.

Runs the criterion bench `audio-features/benches/features.rs` (decode, resample, STFT and
the whole pipeline, from MP3 and from a 16-bit WAV of the same song), times librosa in this
warm Python process (`librosa.load(sr=16000)` + the features, best of 3), and times a fresh
process of each (`choreo features` against `python -c 'import librosa; ...'`, best of 3).
Prints the times and the ratios librosa / choreo.

Usage: CHOREO_PYTHON-style python with librosa: python scripts/bench_features.py
Environment: CHOREO_DATA (default ../shared/data), CARGO_TARGET_DIR (default target).
"""

import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import librosa
import numpy as np
import soundfile

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from librosa_reference import stft755  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parent.parent
DATA = pathlib.Path(os.environ.get("CHOREO_DATA", REPO.parent / "shared" / "data"))
SONG = DATA / "dance-with-melody" / "DANCE_W_3" / "audio.mp3"
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))


def best_of(runs, work):
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


def criterion_seconds(name):
    path = TARGET / "criterion" / "dance_w_3" / name / "new" / "estimates.json"
    return json.loads(path.read_text())["mean"]["point_estimate"] * 1e-9


def load_average():
    return "/".join(f"{value:.2f}" for value in os.getloadavg())


def main():
    if not SONG.is_file():
        sys.exit(f"skipped: {SONG} is missing (set CHOREO_DATA)")
    load_before = load_average()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        wav = tmp / "dance_w_3.wav"
        stereo, sr = librosa.load(SONG, sr=None, mono=False)
        soundfile.write(wav, stereo.T, sr, subtype="PCM_16")

        env = dict(os.environ, CHOREO_BENCH_WAV=str(wav), CARGO_TARGET_DIR=str(TARGET))
        subprocess.run(["cargo", "build", "--release", "-p", "choreo"], cwd=REPO, env=env, check=True)
        subprocess.run(
            ["cargo", "bench", "-p", "audio-features", "--bench", "features", "--", "--noplot"],
            cwd=REPO, env=env, check=True,
        )
        rust = {name: criterion_seconds(name) for name in [
            "decode_mp3_to_mono", "resample_44100_to_16000", "stft755_features",
            "pipeline_mp3", "decode_wav_to_mono", "pipeline_wav"]}

        def librosa_features(path):
            y, _ = librosa.load(path, sr=16_000)
            return stft755(y)

        librosa_features(SONG)  # warm up: imports, numba, caches
        warm_mp3 = best_of(3, lambda: librosa_features(SONG))
        warm_wav = best_of(3, lambda: librosa_features(wav))
        warm_decode = best_of(3, lambda: librosa.load(SONG, sr=None))
        y44, _ = librosa.load(SONG, sr=None)
        warm_resample = best_of(3, lambda: librosa.resample(y44, orig_sr=sr, target_sr=16_000))
        y16 = librosa.resample(y44, orig_sr=sr, target_sr=16_000)
        warm_stft = best_of(3, lambda: stft755(y16))

        choreo = TARGET / "release" / "choreo"
        fresh_choreo = best_of(3, lambda: subprocess.run(
            [choreo, "features", SONG, "-o", tmp / "rust.npy"], check=True,
            stderr=subprocess.DEVNULL))
        script = (f"import sys; sys.path.insert(0, {str(REPO / 'scripts')!r}); import librosa, numpy;"
                  f"from librosa_reference import stft755;"
                  f"y, _ = librosa.load({str(SONG)!r}, sr=16000);"
                  f"numpy.save({str(tmp / 'py.npy')!r}, stft755(y))")
        fresh_python = best_of(3, lambda: subprocess.run([sys.executable, "-c", script], check=True))
        error = np.linalg.norm(np.load(tmp / "rust.npy") - np.load(tmp / "py.npy")) / np.linalg.norm(
            np.load(tmp / "py.npy"))

    rows = [
        ("decode MP3 -> mono 44.1 kHz", warm_decode, rust["decode_mp3_to_mono"]),
        ("resample 44.1 -> 16 kHz", warm_resample, rust["resample_44100_to_16000"]),
        ("stft755 features", warm_stft, rust["stft755_features"]),
        ("whole path from MP3 (warm)", warm_mp3, rust["pipeline_mp3"]),
        ("whole path from 16-bit WAV (warm)", warm_wav, rust["pipeline_wav"]),
        ("fresh process from MP3", fresh_python, fresh_choreo),
    ]
    print(f"\n{'DANCE_W_3 (204 s)':36} {'librosa':>10} {'choreo':>10} {'ratio':>8}")
    for name, python_s, rust_s in rows:
        print(f"{name:36} {python_s:9.3f}s {rust_s:9.3f}s {python_s / rust_s:7.1f}x")
    print(f"(decode of the WAV alone: {rust['decode_wav_to_mono']:.3f} s; "
          f"relative Frobenius difference of the two feature files: {error:.1e})")
    print("floors: >= 2x warm from MP3, >= 5x warm from WAV, >= 10x fresh process")
    print(f"load average (1/5/15 min) before: {load_before}, after: {load_average()}, "
          f"on {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()

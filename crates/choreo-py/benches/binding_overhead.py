"""Binding overhead: `choreo.audio_features(song)` against the Rust CLI's `choreo features song
-o x.npy` on the same file, both the whole path (decode, resample, features). Prints the
median of a few runs of each and their ratio; the goal is a ratio within 1.10.

    python benches/binding_overhead.py [SONG] --cli target/release/choreo [--runs 5]

The CLI's time includes its process start and the .npy write (a few ms); the Python side's
includes the copy into a numpy array.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import choreo

DATA = Path(os.environ.get("CHOREO_DATA", Path(__file__).resolve().parents[3] / ".." / "shared" / "data"))
DEFAULT_SONG = DATA / "dance-with-melody" / "DANCE_W_3" / "audio.mp3"


def timed(call) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("song", nargs="?", type=Path, default=DEFAULT_SONG)
    parser.add_argument("--cli", required=True, type=Path, help="the choreo binary")
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as folder:
        output = Path(folder) / "features.npy"
        command = [str(args.cli), "features", str(args.song), "-o", str(output)]
        subprocess.run(command, check=True, capture_output=True)  # warm the file cache
        python_times, cli_times = [], []
        for _ in range(args.runs):
            python_times.append(timed(lambda: choreo.audio_features(args.song)))
            cli_times.append(timed(lambda: subprocess.run(command, check=True, capture_output=True)))
        ours = choreo.audio_features(args.song)
        theirs = np.load(output)
        assert ours.shape == theirs.shape and np.array_equal(ours, theirs), "different features"

    python_median = statistics.median(python_times)
    cli_median = statistics.median(cli_times)
    print(f"song: {args.song} -> features {ours.shape}")
    print(f"python choreo.audio_features: median {python_median:.3f} s of {args.runs} ({', '.join(f'{t:.3f}' for t in python_times)})")
    print(f"rust CLI choreo features:     median {cli_median:.3f} s of {args.runs} ({', '.join(f'{t:.3f}' for t in cli_times)})")
    print(f"ratio python / CLI: {python_median / cli_median:.3f} (goal <= 1.10)")


if __name__ == "__main__":
    main()

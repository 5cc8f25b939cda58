#!/usr/bin/env python3
"""Time the thesis model in choreo (burn, Rust) and in TensorFlow-CPU (Keras 3) in one run.

Same layers in both: Dense(755->300) -> 3 x LSTM(300) with dropout 0.4 -> Dense(300->100),
Adam(lr 0.006, epsilon 1e-7), MSE. Measured: one inference pass over (1, 1299, 755), one
training step (forward, backward, Adam update) at (1, 1299, 755) and at (16, 256, 755).
Medians of --repeats runs after one warm-up. Prints both sets of timings, how many times faster
choreo is, the arithmetic rate of each (GFLOP/s of the matrix products, the same count for
both), the threads choreo's LSTM recurrence ran on, whether each time is within the issue-13
floor, and the load average before and after (the timings mean little on a busy machine).
--thread-sweep also times choreo with its recurrence forced to 1 and to 2 threads.

Usage: python scripts/bench_model_vs_tensorflow.py [--repeats 3] [--skip-tensorflow] [--thread-sweep]
(set CHOREO_BENCH_BIN to a built `bench_model` example to skip `cargo run`)
Needs `pip install tensorflow-cpu` for the TensorFlow side.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def time_it(repeats, work):
    work()  # warm-up: graph tracing, thread pools
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def tensorflow_timings(repeats):
    os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "2")
    import numpy as np
    import tensorflow as tf
    import keras

    keras.utils.set_random_seed(0)

    def build():
        inputs = keras.Input(shape=(None, 755))
        x = keras.layers.Dense(300)(inputs)
        for _ in range(3):
            x = keras.layers.LSTM(300, return_sequences=True)(x)
            x = keras.layers.Dropout(0.4)(x)
        outputs = keras.layers.Dense(100)(x)
        model = keras.Model(inputs, outputs)
        model.compile(optimizer=keras.optimizers.Adam(learning_rate=0.006, epsilon=1e-7), loss="mse")
        return model

    model = build()
    rng = np.random.default_rng(0)
    x_long = rng.standard_normal((1, 1299, 755), dtype=np.float32)
    y_long = rng.standard_normal((1, 1299, 100), dtype=np.float32)
    x_win = rng.standard_normal((16, 256, 755), dtype=np.float32)
    y_win = rng.standard_normal((16, 256, 100), dtype=np.float32)
    infer = tf.function(lambda x: model(x, training=False))
    return {
        "backend": f"tensorflow {tf.__version__} / keras {keras.__version__}",
        "parameters": int(model.count_params()),
        "inference_1x1299_s": time_it(repeats, lambda: infer(x_long).numpy()),
        "train_step_1x1299_s": time_it(repeats, lambda: model.train_on_batch(x_long, y_long)),
        "train_step_16x256_s": time_it(repeats, lambda: model.train_on_batch(x_win, y_win)),
    }


WORKS = [
    ("inference_1x1299", "inference (1,1299)", 0.12),
    ("train_step_1x1299", "train step (1,1299)", 0.5),
    ("train_step_16x256", "train step (16,256)", 0.6),
]


def choreo_timings(repeats, threads=0):
    # CHOREO_BENCH_BIN: an already built `bench_model` example, to skip cargo.
    prebuilt = os.environ.get("CHOREO_BENCH_BIN")
    command = [prebuilt] if prebuilt else [
        "cargo", "run", "--quiet", "--release", "-p", "choreo-thesis-lstm", "--example", "bench_model", "--",
    ]
    command += ["--repeats", str(repeats), "--threads", str(threads)]
    output = subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return json.loads(output.strip().splitlines()[-1])


def load():
    return "load average {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--skip-tensorflow", action="store_true")
    parser.add_argument("--thread-sweep", action="store_true")
    args = parser.parse_args()

    print(f"{os.cpu_count()} cores, before: {load()}")
    ours = choreo_timings(args.repeats)
    print(f"choreo ({ours['backend']}, {ours['parameters']} parameters, built in {ours['construction_s']:.3f} s)")
    theirs = None
    if not args.skip_tensorflow:
        try:
            theirs = tensorflow_timings(args.repeats)
        except ImportError as error:
            print(f"skipped TensorFlow: {error} (pip install tensorflow-cpu)", file=sys.stderr)
    if theirs:
        print(f"{theirs['backend']} ({theirs['parameters']} parameters)")
    print(f"{'work':<22}{'choreo s':>9}{'TF s':>8}{'faster':>8}{'choreo GFLOP/s':>16}{'TF GFLOP/s':>12}"
          f"{'threads':>9}{'floor s':>9}  within")
    for key, label, floor in WORKS:
        seconds = ours[f"{key}_s"]
        tf_seconds = theirs[f"{key}_s"] if theirs else float("nan")
        gflop = ours[f"{key}_gflop"]
        within = "yes" if seconds <= floor and (not theirs or tf_seconds >= 2 * seconds) else "no"
        print(f"{label:<22}{seconds:>9.3f}{tf_seconds:>8.3f}{tf_seconds / seconds:>7.1f}x"
              f"{gflop / seconds:>16.1f}{gflop / tf_seconds:>12.1f}{ours[f'{key}_threads']:>9}"
              f"{floor:>9.2f}  {within}")
    print("(faster: TensorFlow's time / choreo's; within: choreo at most the floor and at least 2x faster)")

    if args.thread_sweep:
        sweep = {threads: choreo_timings(args.repeats, threads) for threads in (1, 2)}
        print("choreo, LSTM recurrence forced to 1 or 2 threads (large matrix products use all cores):")
        print(f"{'work':<22}{'1 thread s':>12}{'2 threads s':>13}{'GFLOP/s 1':>11}{'GFLOP/s 2':>11}")
        for key, label, _ in WORKS:
            one, two = sweep[1][f"{key}_s"], sweep[2][f"{key}_s"]
            gflop = ours[f"{key}_gflop"]
            print(f"{label:<22}{one:>12.3f}{two:>13.3f}{gflop / one:>11.1f}{gflop / two:>11.1f}")
    print(f"after: {load()}")


if __name__ == "__main__":
    main()

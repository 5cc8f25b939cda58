#!/usr/bin/env python3
"""Time the thesis model in choreo (burn, Rust) and in TensorFlow-CPU (Keras 3) in one run.

Same layers in both: Dense(755->300) -> 3 x LSTM(300) with dropout 0.4 -> Dense(300->100),
Adam(lr 0.006, epsilon 1e-7), MSE. Measured: one inference pass over (1, 1299, 755), one
training step (forward, backward, Adam update) at (1, 1299, 755) and at (16, 256, 755).
Medians of --repeats runs after one warm-up. Prints both sets of timings and ours/TF ratios
(below 1 means choreo is faster).

Usage: python scripts/bench_model_vs_tensorflow.py [--repeats 3] [--skip-tensorflow]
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


def choreo_timings(repeats):
    # CHOREO_BENCH_BIN: an already built `bench_model` example, to skip cargo.
    prebuilt = os.environ.get("CHOREO_BENCH_BIN")
    command = [prebuilt] if prebuilt else [
        "cargo", "run", "--quiet", "--release", "-p", "choreo-model", "--example", "bench_model", "--",
    ]
    command += ["--repeats", str(repeats)]
    output = subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return json.loads(output.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--skip-tensorflow", action="store_true")
    args = parser.parse_args()

    ours = choreo_timings(args.repeats)
    print(f"choreo ({ours['backend']}, {ours['parameters']} parameters)")
    theirs = None
    if not args.skip_tensorflow:
        try:
            theirs = tensorflow_timings(args.repeats)
        except ImportError as error:
            print(f"skipped TensorFlow: {error} (pip install tensorflow-cpu)", file=sys.stderr)
    if theirs:
        print(f"{theirs['backend']} ({theirs['parameters']} parameters)")
    print(f"{'work':<24}{'choreo s':>10}{'tensorflow s':>14}{'ratio':>8}")
    for key, label in [
        ("inference_1x1299_s", "inference (1,1299)"),
        ("train_step_1x1299_s", "train step (1,1299)"),
        ("train_step_16x256_s", "train step (16,256)"),
    ]:
        tf_value = theirs[key] if theirs else float("nan")
        print(f"{label:<24}{ours[key]:>10.3f}{tf_value:>14.3f}{ours[key] / tf_value:>8.2f}")


if __name__ == "__main__":
    main()

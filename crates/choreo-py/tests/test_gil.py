"""Long calls release the GIL: a Python thread keeps running while the core works."""

from __future__ import annotations

import math
import threading
import time

import numpy as np

import choreo

TICK_SECONDS = 0.002
MIN_TICKS = 5


def test_the_measure_sees_a_held_gil() -> None:
    # The reference: builtin `sum` runs in C and keeps the GIL for the whole call.
    ticks, seconds = ticks_during(lambda: sum(range(3 * 10**7)))
    assert seconds > 0.1 and ticks < MIN_TICKS, (ticks, seconds)


def lasting(call, seconds: float = 0.3):
    """`call` repeated often enough to last about `seconds` on this machine (one call timed
    first): a fixed workload that is long enough on one machine is too short on a faster one."""
    start = time.perf_counter()
    call()
    once = time.perf_counter() - start
    repeats = max(1, math.ceil(seconds / max(once, 1e-4)))
    return lambda: [call() for _ in range(repeats)]


def ticks_during(call) -> tuple[int, float]:
    """Runs `call` while another thread records a time stamp every TICK_SECONDS; returns how
    many stamps fall strictly inside the call, and the call's duration."""
    stamps: list[float] = []
    stop = threading.Event()

    def ticker() -> None:
        while not stop.is_set():
            stamps.append(time.perf_counter())
            time.sleep(TICK_SECONDS)

    thread = threading.Thread(target=ticker)
    thread.start()
    time.sleep(0.05)
    start = time.perf_counter()
    call()
    end = time.perf_counter()
    stop.set()
    thread.join()
    return sum(start < stamp < end for stamp in stamps), end - start


def test_audio_features_lets_other_threads_run() -> None:
    # Ten minutes of noise at 16 kHz, as often as lasts 0.3 s: the features run at thousands
    # of times real time, and three calls took 0.09 s on a Zen 5.
    y = np.random.default_rng(0).standard_normal(16_000 * 600).astype(np.float32)
    ticks, seconds = ticks_during(lasting(lambda: choreo.audio_features(y)))
    # With the GIL held the ticker cannot run during the call (a C call that holds it, such as
    # `sum(range(3 * 10**7))` for a second, lets through at most the one stamp at its start);
    # released, it ticks every 2 ms, or every 20 ms on a machine whose cores are all busy.
    assert seconds > 0.1, "the call is too short to measure"
    assert ticks >= MIN_TICKS, (ticks, seconds)


def test_time_stretch_lets_other_threads_run() -> None:
    y = np.random.default_rng(0).standard_normal(22_050 * 120).astype(np.float32)
    ticks, seconds = ticks_during(lasting(lambda: choreo.time_stretch(y, 1.1)))
    assert seconds > 0.1, "the call is too short to measure"
    assert ticks >= MIN_TICKS, (ticks, seconds)


def test_generate_lets_other_threads_run() -> None:
    model = choreo.Model.default(method="thesis")
    # Two minutes of random features at 26 fps: the LSTM over 3120 frames.
    features = np.random.default_rng(0).standard_normal((26 * 120, 755)).astype(np.float32)
    ticks, seconds = ticks_during(lasting(lambda: model.generate(features)))
    assert seconds > 0.1, "the call is too short to measure"
    assert ticks >= MIN_TICKS, (ticks, seconds)

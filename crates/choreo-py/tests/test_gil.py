"""Long calls release the GIL: a Python thread keeps running while the core works."""

from __future__ import annotations

import threading
import time

import numpy as np

import choreo

TICK_SECONDS = 0.002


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
    # Five minutes of noise at 16 kHz: long enough to measure, short enough for a test.
    y = np.random.default_rng(0).standard_normal(16_000 * 300).astype(np.float32)
    ticks, seconds = ticks_during(lambda: choreo.audio_features(y))
    # With the GIL held the ticker could not run at all during the call (the Rust loop never
    # gives it up); released, it ticks about every 2 ms. Ask for a quarter of that rate.
    assert seconds > 0.05, "the call is too short to measure"
    assert ticks > 0.25 * seconds / TICK_SECONDS, (ticks, seconds)


def test_time_stretch_lets_other_threads_run() -> None:
    y = np.random.default_rng(0).standard_normal(22_050 * 60).astype(np.float32)
    ticks, seconds = ticks_during(lambda: choreo.time_stretch(y, 1.1))
    assert seconds > 0.05, "the call is too short to measure"
    assert ticks > 0.25 * seconds / TICK_SECONDS, (ticks, seconds)

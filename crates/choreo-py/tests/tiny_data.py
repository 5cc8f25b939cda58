"""A tiny paired data set written by the tests themselves: short BVH motions of a two-joint
skeleton at 26 fps beside WAV songs (rising tones with a beat), and a ``dataset.toml``
(design §5 manifest layout) with a train/val split."""

from __future__ import annotations

import wave
from pathlib import Path

import numpy as np

SAMPLE_RATE = 16_000
FPS = 26
JOINTS = ["Hips", "Spine"]

# The smallest network that trains in a blink: whole sequences, one per batch.
TINY_CONFIG = {
    "model": {"hidden": 8, "lstm_layers": 1, "dropout": 0.0},
    "training": {
        "epochs": 3,
        "early_stopping_patience": 0,
        "checkpoint_every_steps": 1,
        "windows": {"length": 0, "batch_size": 1},
    },
}

TINY_CONFIG_TOML = """\
[model]
hidden = 8
lstm_layers = 1
dropout = 0.0

[training]
epochs = 3
early_stopping_patience = 0
checkpoint_every_steps = 1

[training.windows]
length = 0
batch_size = 1
"""


def write_wav(path: Path, samples: np.ndarray, sr: int = SAMPLE_RATE) -> None:
    """A 16-bit mono WAV of ``samples`` (floats in [-1, 1])."""
    pcm = (np.clip(samples, -1.0, 1.0) * 32767).astype("<i2")
    with wave.open(str(path), "wb") as file:
        file.setnchannels(1)
        file.setsampwidth(2)
        file.setframerate(sr)
        file.writeframes(pcm.tobytes())


def tone(samples: int, pitch_hz: float, sr: int = SAMPLE_RATE) -> np.ndarray:
    """A tone rising by an octave over its length, with a click every half second."""
    t = np.arange(samples) / sr
    duration = samples / sr
    phase = 2 * np.pi * pitch_hz * (t + t**2 / (2 * duration))
    clicks = np.where(np.arange(samples) % (sr // 2) < 200, 0.4, 0.0)
    return (0.3 * np.sin(phase) + clicks).astype(np.float32)


def bvh_text(frames: int, phase: float) -> str:
    """Hips (6 channels) and Spine (3 channels), turning smoothly, at 26 fps."""
    lines = [
        "HIERARCHY",
        "ROOT Hips",
        "{",
        "  OFFSET 0 0 0",
        "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
        "  JOINT Spine",
        "  {",
        "    OFFSET 0 10 0",
        "    CHANNELS 3 Zrotation Xrotation Yrotation",
        "    End Site",
        "    {",
        "      OFFSET 0 10 0",
        "    }",
        "  }",
        "}",
        "MOTION",
        f"Frames: {frames}",
        f"Frame Time: {1 / FPS:.8f}",
    ]
    for frame in range(frames):
        t = frame / FPS + phase
        hips = [0, 90, 0, 20 * np.sin(2 * t), 10 * np.cos(3 * t), 5 * np.sin(t)]
        spine = [15 * np.sin(4 * t), 25 * np.cos(2 * t), 0]
        lines.append(" ".join(f"{value:.4f}" for value in hips + spine))
    return "\n".join(lines) + "\n"


def write_tiny_dataset(folder: Path, seconds: float = 2.0) -> Path:
    """Three pairs, ``a`` and ``b`` for training and ``c`` for validation; returns ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    frames = int(seconds * FPS)
    samples = int(seconds * SAMPLE_RATE)
    manifest = []
    for name, pitch, split in [("a", 220.0, "train"), ("b", 330.0, "train"), ("c", 275.0, "val")]:
        (folder / f"{name}.bvh").write_text(bvh_text(frames, phase=pitch / 100))
        write_wav(folder / f"{name}.wav", tone(samples, pitch))
        manifest.append(
            f'[[pair]]\nmotion = "{name}.bvh"\naudio = "{name}.wav"\n'
            f'audio_offset_s = 0.0\nsplit = "{split}"\n'
        )
    (folder / "dataset.toml").write_text("\n".join(manifest))
    return folder

"""choreo: turn music into dance.

Motion capture (BVH) in and out, the thesis's music features, and the music-to-motion model,
with numpy arrays in and out. The work is done by a Rust core (``choreo._choreo``); long calls
release the GIL.

>>> import choreo
>>> motion = choreo.read_bvh("dance.bvh")              # doctest: +SKIP
>>> motion.resample(26).center().write_bvh("out.bvh")  # doctest: +SKIP
>>> features = choreo.audio_features("song.mp3")       # (frames, 755) float32  # doctest: +SKIP
>>> dance = choreo.Model.default().generate("song.mp3")  # a Motion at 26 fps  # doctest: +SKIP
>>> for frame in choreo.live("song.mp3"):  # made as the song plays  # doctest: +SKIP
...     print(frame.shape)                  # (channels,) float64
"""

from __future__ import annotations

from ._choreo import (
    LiveDance,
    Model,
    Motion,
    __version__,
    audio_features,
    beat_track,
    dance,
    evaluate,
    import_bvh_pairs,
    import_dance_with_melody,
    live,
    load_audio,
    read_bvh,
    rhythm,
    time_stretch,
)
from ._errors import (
    AudioError,
    AudioFileNotFoundError,
    BvhError,
    BvhFileNotFoundError,
    ChoreoError,
    DatasetError,
    DatasetFileNotFoundError,
    ModelError,
    ModelFileNotFoundError,
    ModelInputError,
)
from ._training import train

__all__ = [
    "AudioError",
    "AudioFileNotFoundError",
    "BvhError",
    "BvhFileNotFoundError",
    "ChoreoError",
    "DatasetError",
    "DatasetFileNotFoundError",
    "ModelError",
    "ModelFileNotFoundError",
    "ModelInputError",
    "LiveDance",
    "Model",
    "Motion",
    "__version__",
    "audio_features",
    "beat_track",
    "dance",
    "evaluate",
    "import_bvh_pairs",
    "import_dance_with_melody",
    "live",
    "load_audio",
    "read_bvh",
    "rhythm",
    "time_stretch",
    "train",
]

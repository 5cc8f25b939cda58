"""Type stubs of choreo. Arrays are numpy arrays; shapes are in the docstrings."""

import os
import pathlib
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Literal, TypedDict, final, overload

import numpy as np
import numpy.typing as npt

from ._errors import (
    AudioError as AudioError,
    AudioFileNotFoundError as AudioFileNotFoundError,
    BvhError as BvhError,
    BvhFileNotFoundError as BvhFileNotFoundError,
    ChoreoError as ChoreoError,
    DatasetError as DatasetError,
    DatasetFileNotFoundError as DatasetFileNotFoundError,
    ModelError as ModelError,
    ModelFileNotFoundError as ModelFileNotFoundError,
    ModelInputError as ModelInputError,
)

__version__: str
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

_Path = str | os.PathLike[str]
_Float32Array = npt.NDArray[np.float32]

@final
class Motion:
    """A motion-capture clip: a skeleton (joint hierarchy with rest offsets) and its frames."""

    @staticmethod
    def from_bvh_string(text: str) -> Motion:
        """Parses the text of a BVH file; raises :class:`BvhError` with ``line`` set."""
    @property
    def fps(self) -> float:
        """Frames per second (``1 / frame_time``)."""
    @property
    def frame_time(self) -> float:
        """Seconds between two frames."""
    @property
    def frame_count(self) -> int:
        """Number of frames."""
    def __len__(self) -> int: ...
    @property
    def duration(self) -> float:
        """Duration in seconds, ``frame_count * frame_time``."""
    @property
    def joint_names(self) -> list[str]:
        """Names of all joints, in file (depth-first) order."""
    @property
    def parents(self) -> list[int]:
        """Index of each joint's parent in ``joint_names``; ``-1`` for a root."""
    @property
    def rotating_joints(self) -> list[str]:
        """Names of the joints with rotation channels: the joint axis of ``quaternions``."""
    @property
    def channel_names(self) -> list[str]:
        """``"Joint.Xrotation"`` names: the column axis of ``channel_values``."""
    @property
    def channel_values(self) -> npt.NDArray[np.float64]:
        """Channel values as in the file, shape ``(frames, channels)``, float64 (file units,
        degrees)."""
    @property
    def quaternions(self) -> _Float32Array:
        """Local joint rotations, unit ``(x, y, z, w)``, shape
        ``(frames, len(rotating_joints), 4)``, float32, hemisphere-continuous."""
    def positions(self) -> _Float32Array:
        """World joint positions, shape ``(frames, len(joint_names), 3)``, float32, file units."""
    def resample(self, fps: float) -> Motion:
        """The motion at ``fps`` frames per second (slerped rotations)."""
    def center(self) -> Motion:
        """The motion without translation (every position channel 0)."""
    def reorder(self, order: str = "ZXY") -> Motion:
        """The same pose with rotation channels in Euler ``order``."""
    def with_quaternions(
        self,
        quaternions: npt.ArrayLike,
        fps: float | None = None,
        order: str = "ZXY",
    ) -> Motion:
        """A motion of this skeleton from quaternions of shape
        ``(frames, len(rotating_joints), 4)``."""
    def retarget(
        self,
        skeleton: Motion | _Path,
        map: Mapping[str, str] | None = None,
    ) -> Motion:
        """This motion on another skeleton (a Motion or a BVH file), joints matched by name
        (``map``: target joint -> source joint for others); ``ValueError`` when it lacks hips,
        spine or legs."""
    def write_bvh(self, path: _Path, precision: int = 6) -> None:
        """Writes the motion as BVH text, atomically; a FIFO or a character device
        (``/dev/stdout``) is written into, never replaced."""
    def write_gltf(self, path: _Path, mesh: bool = True, scale: float | None = None) -> None:
        """Writes the motion as glTF 2.0, atomically: ``.glb`` (binary) or ``.gltf`` (JSON,
        buffer embedded) by the extension; a skin, one animation and, with ``mesh``, a skinned
        body. Positions are the BVH's units times ``scale`` (0.01: centimetres to metres);
        without it, :meth:`gltf_scale`."""
    def gltf_scale(self) -> float:
        """Metres per BVH unit of the unit guessed from the figure's rest height (closest to a
        person's 1.7 m among m, dm, cm, mm, inches and CMU's 1/0.45 inch); 1 without height."""
    def to_bvh_string(self, precision: int = 6) -> str:
        """The motion as BVH text."""
    def to_html(
        self,
        audio: _Path | None = None,
        audio_offset: float = 0.0,
        width: int = 640,
        height: int = 480,
    ) -> str:
        """The self-contained HTML page of the stick-figure player: the page
        ``choreo render -o dance.html`` writes. With ``audio``, it holds the part of that song
        that plays with the motion (from second ``audio_offset``), as a 22.05 kHz mono WAV."""
    def show(
        self,
        audio: _Path | None = None,
        audio_offset: float = 0.0,
        width: int = 640,
        height: int = 480,
    ) -> str | None:
        """Shows the player inline (IPython) or in the browser (returns the file's path)."""
    def _repr_html_(self) -> str: ...

def read_bvh(path: _Path) -> Motion:
    """Reads the BVH file at ``path``."""

def load_audio(path: _Path, sr: int | None = 16000) -> tuple[_Float32Array, int]:
    """Loads an audio file as mono float32 at ``sr`` Hz; returns ``(y, sr)``."""

def audio_features(
    path_or_array: _Path | npt.ArrayLike,
    sr: int = 16000,
    fps: int = 26,
    n_fft: int = 300,
    hop_length: int = 150,
) -> _Float32Array:
    """The ``stft755`` features, shape ``(frames, 755)`` with the defaults, float32."""

def time_stretch(y: npt.ArrayLike, rate: float) -> _Float32Array:
    """Phase-vocoder time stretch; ``rate > 1`` is faster. Shape ``(round(n / rate),)``."""

@overload
def beat_track(
    y: npt.ArrayLike, sr: int = 22050, units: Literal["frames"] = "frames"
) -> tuple[float, npt.NDArray[np.int64]]: ...
@overload
def beat_track(
    y: npt.ArrayLike, sr: int = 22050, *, units: Literal["time"]
) -> tuple[float, npt.NDArray[np.float64]]: ...

# What choreo.rhythm returns (a plain dict at runtime).
class _Rhythm(TypedDict):
    tempo_bpm: float
    beats: npt.NDArray[np.float64]
    downbeats: npt.NDArray[np.float64]
    beats_per_bar: int
    beat_division: int
    time_signature: str
    metre_confidence: float
    warnings: list[str]

def rhythm(path_or_y: _Path | npt.ArrayLike, sr: int = 22050) -> _Rhythm:
    """Beats, tempo, metre and downbeats (seconds) of a song file or a mono signal."""

@final
class Model:
    """A model that dances: the beat-synchronous choreography generator (the default) or the
    thesis LSTM network, with its skeleton."""

    @staticmethod
    def load(path: _Path, method: Literal["choreography", "thesis"] | None = None) -> Model:
        """The model of a model directory: its choreography library or its thesis network
        (``None``: the library if it has one); raises :class:`ModelFileNotFoundError` when
        it is missing."""
    @staticmethod
    def default(method: Literal["choreography", "thesis"] = "choreography") -> Model:
        """The built-in model: the choreography generator, or the thesis network
        (Dance-with-Melody, 17 joints, 26 fps, ``stft755``)."""
    @property
    def method(self) -> Literal["choreography", "thesis"]:
        """Which generator dances."""
    @property
    def fps(self) -> float:
        """Frames per second of the motion generated (and of the thesis's features)."""
    @property
    def feature_dim(self) -> int | None:
        """Columns of the audio features the thesis network reads (755); ``None`` for the
        choreography generator."""
    @property
    def joint_names(self) -> list[str]:
        """Joints of the model's skeleton, one quaternion each."""
    @property
    def config(self) -> dict[str, Any] | None:
        """The thesis network's training configuration (``fps``, ``model``, ``training``);
        ``None`` for the choreography generator."""
    @property
    def path(self) -> pathlib.Path | None:
        """The model directory, ``None`` for the built-in model."""
    def generate(
        self,
        path_or_features: _Path | npt.ArrayLike,
        seed: int = 0,
        style: str | None = None,
        energy: float | Literal["low", "normal", "high"] | None = None,
        force: bool = False,
        area: tuple[float, float] | None = None,
        keys: Sequence[
            tuple[float, Motion | _Path, int, tuple[float, float] | None, float | None]
            | tuple[float, Motion | _Path, int]
            | tuple[float, Motion | _Path]
            | Mapping[str, Any]
        ]
        | None = None,
    ) -> Motion:
        """A dance for a song, or (thesis network only) for its features of shape
        ``(frames, feature_dim)``: ``frames`` frames at ``fps``, quaternions
        ``(frames, len(joint_names), 4)``; the same seed gives the same dance. ``style``
        (choreography generator: one of the model's styles, or ``'auto'``/``None``), ``force``
        (dance a style of another metre than the song's) and ``energy`` (0 calm to 1 lively,
        or ``'low'``/``'normal'``/``'high'``) direct the dance; bad ones raise ``ValueError``.
        ``area`` (width, depth in metres) keeps the root inside a floor rectangle centred where
        the dance starts; ``keys`` are ``(seconds, pose, frame)`` the dance passes through, or
        ``(seconds, pose, frame, position, heading)`` that also put the root at ``position``
        (``(x, z)`` metres from where the dance starts) facing ``heading`` (degrees about the
        up axis, 0 facing +z), either ``None``; or dicts ``{"time", "pose", "frame",
        "position", "heading"}`` as a ``--keys`` TOML file's ``[[key]]`` (the last three
        optional)."""

def train(
    data_dir: _Path,
    out_dir: _Path,
    config: Mapping[str, Any] | _Path | None = None,
    *,
    method: Literal["choreography", "thesis"] | None = None,
    progress: bool
    | Callable[[int, int], object]
    | Callable[[int, int, dict[str, Any]], object] = True,
    resume: bool = False,
    max_steps: int | None = None,
) -> dict[str, Any]:
    """Trains a model into ``out_dir``, like ``choreo train``: the choreography library
    (``method='choreography'``, the default unless ``config``, ``resume`` or ``max_steps`` is
    given; ``progress(done, total)`` per analysed dance) or the thesis network
    (``method='thesis'``; ``progress(step, total, metrics)``; Ctrl-C stops at the next step
    with it checkpointed and raises ``KeyboardInterrupt``), or a bar."""

def evaluate(
    data_dir: _Path,
    model: Model | _Path | None = None,
    *,
    split: Literal["train", "val", "all"] | None = "val",
    stretch_test: bool = True,
    seed: int = 0,
    mse: bool = False,
    progress: bool | Callable[[int, int, str], object] = True,
) -> dict[str, Any]:
    """The dance-metric table of ``choreo eval`` (every generator and control danced to the
    songs of ``split``, scored against the real dances: ``{'split', 'table', 'novelty'}``,
    or ``{'train': ..., 'val': ...}`` for ``'all'``); with ``mse=True`` the thesis network's
    MSE, SSE and mean angle (degrees) per sequence and split against the mean-pose and
    nearest-neighbour baselines. ``progress(done, total, what)`` or a text bar."""

def import_dance_with_melody(source: _Path, destination: _Path) -> list[dict[str, Any]]:
    """The Dance-with-Melody points as a BVH data set with a ``dataset.toml``."""

def import_bvh_pairs(
    source: _Path,
    destination: _Path,
    fps: float | None = None,
    map: Mapping[str, str] | None = None,
    skeleton: Motion | _Path | None = None,
) -> list[dict[str, Any]]:
    """A folder of ``NAME.bvh`` + song pairs of any skeleton as a BVH data set: resampled to
    ``fps`` (default 25), retargeted onto ``skeleton`` (default the built-in model's) with
    ``map`` (target joint -> source joint) for names the table does not know."""


@final
class LiveDance:
    """A dance made while a song plays: iterate over it for its frames, each made when the
    music up to it has been heard. Made by :func:`choreo.live`."""

    def __iter__(self) -> LiveDance: ...
    def __next__(self) -> npt.NDArray[np.float64]:
        """The next frame: shape ``(channels,)``, in ``skeleton.channel_names`` order."""
    @property
    def skeleton(self) -> Motion:
        """The dance's skeleton as a :class:`Motion` without frames."""
    @property
    def fps(self) -> float:
        """Frames per second."""
    @property
    def heard_s(self) -> float:
        """Seconds of the song heard so far."""
    @property
    def tempo_bpm(self) -> float:
        """The tempo heard now, in beats per minute (0 before the beat tracker locks)."""

def live(
    path: _Path,
    seed: int = 0,
    metre: int | None = None,
    model: _Path | None = None,
) -> LiveDance:
    """A dance made while the song plays: an iterator of its frames (float64, shape
    ``(channels,)``, 26 fps), the dance ``choreo live SONG --simulate -o OUT.bvh`` writes."""

def dance(
    path: _Path,
    method: Literal["choreography", "thesis"] = "choreography",
    seed: int = 0,
    model: _Path | None = None,
) -> Motion:
    """A dance for a song: ``"choreography"`` (the default: real motion re-composed on the
    song's beats) or ``"thesis"`` (the LSTM network); the same seed gives the same dance."""

"""The exceptions of choreo.

Every error of the Rust core arrives as one of these; a panic of the core (a bug) arrives as a
plain :class:`ChoreoError`. A missing file raises a class that is both the domain's error and
the builtin :class:`FileNotFoundError`, so either ``except`` clause catches it.
"""

from __future__ import annotations


class ChoreoError(Exception):
    """Base class of every error raised by choreo."""


class BvhError(ChoreoError):
    """A BVH file could not be read or written.

    Attributes ``path`` (the file, or ``None`` for text) and ``line`` (1-based, or ``None``
    when the error is not about a line of the text) locate the problem.
    """

    path: str | None = None
    line: int | None = None


class AudioError(ChoreoError):
    """A song could not be decoded or its features computed."""


class ModelError(ChoreoError):
    """A model could not be loaded, trained, run or evaluated."""


class DatasetError(ModelError):
    """A data set could not be opened or read: its folder, dataset.toml, or a file it lists.

    A BVH file of the data set that cannot be read raises :class:`BvhError`, and a song
    :class:`AudioError`, as anywhere else."""


class BvhFileNotFoundError(BvhError, FileNotFoundError):
    """The BVH file does not exist."""


class AudioFileNotFoundError(AudioError, FileNotFoundError):
    """The audio file does not exist."""


class DatasetFileNotFoundError(DatasetError, FileNotFoundError):
    """The data-set folder, or a file its dataset.toml lists, does not exist. ``filename`` is
    the missing path."""


class ModelFileNotFoundError(ModelError, FileNotFoundError):
    """The model directory (or a file in it), or a configuration file, does not exist.
    ``filename`` is the missing path."""


class ModelInputError(ModelError, ValueError):
    """Input that does not fit the model: audio features whose dimension is not the model's,
    or a data set whose skeleton or features differ from the model's."""

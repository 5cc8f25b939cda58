"""``choreo.train``: the Rust core trains (without the GIL); this module shows its progress."""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Callable, Mapping
from typing import Any

# The compiled core has no stubs of its own: its public part is typed in __init__.pyi.
from . import _choreo  # type: ignore[attr-defined]

ProgressCallback = Callable[[int, int, dict[str, Any]], object]


def train(
    data_dir: str | os.PathLike[str],
    out_dir: str | os.PathLike[str],
    config: Mapping[str, Any] | str | os.PathLike[str] | None = None,
    *,
    progress: bool | ProgressCallback = True,
    resume: bool = False,
    max_steps: int | None = None,
) -> dict[str, Any]:
    """Train a music-to-motion model on a data set.

    The thesis network (``Linear -> LSTMs -> Linear``) learns the joint quaternions of each
    pair's motion from its ``stft755`` audio features, with Adam on a masked MSE, one
    validation loss per epoch, early stopping and crash-safe checkpoints in ``out_dir``
    (see ``MODEL``/``CHECKPOINT`` in its layout). Training runs in the Rust core without
    the GIL.

    Parameters
    ----------
    data_dir : str or os.PathLike
        A data set folder (a ``dataset.toml`` or stem pairs, design §5). Pairs without a
        split are trained on, ``val`` pairs drive early stopping, ``test`` pairs are left out.
    out_dir : str or os.PathLike
        The model directory to write (created if missing); load it with
        :meth:`Model.load`.
    config : dict, str, os.PathLike or None
        The training configuration, as a dict or the path of a TOML file with the nesting of
        ``Model.config``: ``fps`` (frames per second of features and motion), ``model``
        (``hidden``, ``lstm_layers``, ``dropout``; ``input_dim`` and ``joints`` come from
        the data) and ``training`` (``learning_rate``, ``epochs``,
        ``early_stopping_patience``, ``checkpoint_every_steps``, ``seed``, ``windows``:
        ``length``, ``stride``, ``batch_size`` in frames and windows...). Values given
        replace those of the thesis's configuration at 26 fps; an unknown key is a
        ``ValueError``. Ignored with ``resume=True`` (the directory's own is used).
    progress : bool or callable
        ``True``: a progress bar (tqdm's when tqdm is installed, in a notebook or a terminal;
        else a line of text on stderr). ``False``: nothing. A callable is called as
        ``progress(step, total, metrics)`` for every report: ``step`` optimizer steps done,
        ``total`` planned (``epochs * batches_per_epoch``, at most ``max_steps``; early
        stopping may end sooner) and ``metrics`` a dict with ``event`` (``'step'``,
        ``'checkpoint'``, ``'epoch_end'`` or ``'finished'``), ``epoch`` (the epoch in
        progress, 0-based; from ``'epoch_end'`` on, the epochs done), ``epochs``, ``batch``, ``batches_per_epoch``, ``train_loss`` (last batch),
        ``val_loss`` (last epoch's, or ``None``), ``elapsed_s`` and ``eta_s`` (seconds).
        An exception it raises stops training like Ctrl-C and is raised by ``train``.
    resume : bool
        Continue from the checkpoint in ``out_dir`` (weights, optimizer state, position in
        the epoch) instead of starting afresh.
    max_steps : int or None
        Stop after this many optimizer steps in total (counting the steps of earlier runs).

    Returns
    -------
    summary : dict
        ``model_dir``, ``steps``, ``epochs``, ``best_val_loss``, ``final_train_loss`` (mean
        of the last epoch's batches), ``stopped_early`` and ``history`` (one dict per step:
        ``step``, ``epoch``, ``train_loss``, ``val_loss``).

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C: training stops at the next step, which is saved as the checkpoint
        (``resume=True`` continues from it); ``out_dir`` loads with :meth:`Model.load`.
        Ctrl-C while the data set is still loading takes effect at the first step.
    ModelFileNotFoundError
        For a missing data set, a file it lists, or (``resume=True``) a missing checkpoint.
    ValueError
        For a configuration value that is unknown or out of range.
    ModelError, BvhError, AudioError
        For data that cannot be read or used.
    """
    callback, bar = _progress_callback(progress)
    try:
        return _choreo._train(data_dir, out_dir, config, callback, resume, max_steps)
    finally:
        if bar is not None:
            bar.close()


def _progress_callback(
    progress: bool | ProgressCallback,
) -> tuple[ProgressCallback | None, _Bar | None]:
    if callable(progress):
        return progress, None
    if progress:
        bar = _TqdmBar() if _tqdm_class() is not None else _TextBar()
        return bar.update, bar
    return None, None


def _tqdm_class() -> Any:
    try:
        # Imported by name: tqdm is optional, and it ships no type stubs.
        return importlib.import_module("tqdm.auto").tqdm
    except ImportError:
        return None


class _Bar:
    def update(self, step: int, total: int, metrics: dict[str, Any]) -> None:
        raise NotImplementedError

    def close(self) -> None:
        raise NotImplementedError


def _loss_text(metrics: dict[str, Any]) -> str:
    def number(value: float | None) -> str:
        return "-" if value is None else f"{value:.4f}"

    # After the last epoch, `epoch` counts the epochs done: show the last one.
    epoch = min(metrics["epoch"] + 1, metrics["epochs"])
    return (
        f"epoch {epoch}/{metrics['epochs']} "
        f"loss {number(metrics['train_loss'])} val {number(metrics['val_loss'])}"
    )


class _TqdmBar(_Bar):
    """tqdm's bar: a widget in a notebook, a line in a terminal."""

    def __init__(self) -> None:
        self._bar: Any = None

    def update(self, step: int, total: int, metrics: dict[str, Any]) -> None:
        if self._bar is None:
            self._bar = _tqdm_class()(total=total, unit="step", desc="train")
        self._bar.total = total
        self._bar.n = step
        self._bar.set_postfix_str(_loss_text(metrics), refresh=False)
        self._bar.refresh()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


class _TextBar(_Bar):
    """One line on stderr, redrawn in place: ``[#####.....] 50/100 epoch 2/4 loss ...``."""

    WIDTH = 30

    def __init__(self) -> None:
        self._drawn = False

    def update(self, step: int, total: int, metrics: dict[str, Any]) -> None:
        filled = self.WIDTH * step // total if total > 0 else 0
        bar = "#" * filled + "." * (self.WIDTH - filled)
        sys.stderr.write(f"\r[{bar}] {step}/{total} {_loss_text(metrics)}")
        sys.stderr.flush()
        self._drawn = True

    def close(self) -> None:
        if self._drawn:
            sys.stderr.write("\n")
            sys.stderr.flush()

"""``choreo.train``: the Rust core trains (without the GIL); this module picks the generator
to train, like ``choreo train``, and shows the progress."""

from __future__ import annotations

import importlib
import os
import sys
from collections.abc import Callable, Mapping
from typing import Any, Literal

# The compiled core has no stubs of its own: its public part is typed in __init__.pyi.
from . import _choreo  # type: ignore[attr-defined]

ProgressCallback = Callable[[int, int, dict[str, Any]], object]
DanceProgressCallback = Callable[[int, int], object]


def train(
    data_dir: str | os.PathLike[str],
    out_dir: str | os.PathLike[str],
    config: Mapping[str, Any] | str | os.PathLike[str] | None = None,
    *,
    method: Literal["choreography", "thesis"] | None = None,
    progress: bool | ProgressCallback | DanceProgressCallback = True,
    resume: bool = False,
    max_steps: int | None = None,
) -> dict[str, Any]:
    """Train a music-to-motion model on a data set, like ``choreo train``.

    Two generators can be trained (``method``):

    * ``'choreography'`` (the default): the beat-synchronous choreography library. Every
      training dance is analysed (its song's beats and bars, its motion cut into units, one
      per beat), the units are linked into a graph of good transitions and a music match, all
      written to ``out_dir/choreography`` (seconds to a minute).
    * ``'thesis'``: the thesis network (``Linear -> LSTMs -> Linear``) learns the joint
      quaternions of each pair's motion from its ``stft755`` audio features, with Adam on a
      masked MSE, one validation loss per epoch, early stopping and crash-safe checkpoints in
      ``out_dir`` (see ``MODEL``/``CHECKPOINT`` in its layout).

    Training runs in the Rust core without the GIL.

    Parameters
    ----------
    data_dir : str or os.PathLike
        A data set folder (a ``dataset.toml`` or stem pairs, design §5). Pairs without a
        split are trained on; for the thesis network ``val`` pairs drive early stopping;
        ``test`` pairs (and, for the choreography library, ``val`` pairs) are left out.
    out_dir : str or os.PathLike
        The model directory to write (created if missing); load it with
        :meth:`Model.load`.
    config : dict, str, os.PathLike or None
        Thesis network only. The training configuration, as a dict or the path of a TOML file
        with the nesting of ``Model.config``: ``fps`` (frames per second of features and
        motion), ``model`` (``hidden``, ``lstm_layers``, ``dropout``; ``input_dim`` and
        ``joints`` come from the data) and ``training`` (``learning_rate``, ``epochs``,
        ``early_stopping_patience``, ``checkpoint_every_steps``, ``seed``, ``windows``:
        ``length``, ``stride``, ``batch_size`` in frames and windows...). Values given
        replace those of the thesis's configuration at 26 fps; an unknown key is a
        ``ValueError``. Ignored with ``resume=True`` (the directory's own is used).
    method : {'choreography', 'thesis'} or None
        The generator to train. ``None``: ``'thesis'`` when a thesis-only argument is given
        (``config``, ``resume=True`` or ``max_steps``), else ``'choreography'`` (the rule of
        ``choreo train``'s ``--method``).
    progress : bool or callable
        ``True``: a progress bar (tqdm's when tqdm is installed, in a notebook or a terminal;
        else a line of text on stderr). ``False``: nothing. A callable is called, for the
        choreography library, as ``progress(done, total)`` after each analysed dance
        (``total`` dances); for the thesis network as ``progress(step, total, metrics)`` for
        every report: ``step`` optimizer steps done, ``total`` planned
        (``epochs * batches_per_epoch``, at most ``max_steps``; early stopping may end
        sooner) and ``metrics`` a dict with ``event`` (``'step'``, ``'checkpoint'``,
        ``'epoch_end'`` or ``'finished'``), ``epoch`` (the epoch in progress, 0-based; from
        ``'epoch_end'`` on, the epochs done), ``epochs``, ``batch``, ``batches_per_epoch``,
        ``train_loss`` (last batch), ``val_loss`` (last epoch's, or ``None``), ``elapsed_s``
        and ``eta_s`` (seconds). An exception it raises stops training like Ctrl-C and is
        raised by ``train``.
    resume : bool
        Thesis network only. Continue from the checkpoint in ``out_dir`` (weights, optimizer
        state, position in the epoch) instead of starting afresh.
    max_steps : int or None
        Thesis network only. Stop after this many optimizer steps in total (counting the
        steps of earlier runs).

    Returns
    -------
    summary : dict
        ``method`` and ``model_dir``; for the choreography library its graph: ``units``,
        ``edges`` (natural successors included), ``jumps`` (edges to another place or
        dance), and the shares (0 to 1) of units that some edge reaches (``reachable``), that
        have an outgoing edge (``can_continue``) and that lie in the largest strongly
        connected part (``largest_component``); for the thesis network ``steps``, ``epochs``,
        ``best_val_loss``, ``final_train_loss`` (mean of the last epoch's batches),
        ``stopped_early`` and ``history`` (one dict per step: ``step``, ``epoch``,
        ``train_loss``, ``val_loss``).

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C. The thesis network stops at the next step, which is saved as the
        checkpoint (``resume=True`` continues from it); ``out_dir`` loads with
        :meth:`Model.load`. Ctrl-C while the data set is still loading takes effect at the
        first step. The choreography library's analysis cannot be cut short: Ctrl-C (or an
        exception of ``progress``) is raised when it ends, and nothing is written.
    DatasetFileNotFoundError
        For a missing data set or a file its ``dataset.toml`` lists (also a
        ``FileNotFoundError``).
    ModelFileNotFoundError
        For a missing configuration file or (``resume=True``) a missing checkpoint.
    DatasetError
        For a data set that cannot be opened or read (a malformed ``dataset.toml``, ...).
    ValueError
        For an unknown ``method``, ``method='choreography'`` with a thesis-only argument, or
        a configuration value that is unknown or out of range.
    ModelError, BvhError, AudioError
        For data that cannot be used (for example a data set without training pairs), a
        BVH file that cannot be read or a song that cannot be decoded.

    Examples
    --------
    >>> summary = choreo.train("my_data", "my_model")  # doctest: +SKIP
    >>> choreo.Model.load("my_model").method  # doctest: +SKIP
    'choreography'
    >>> net = choreo.train("my_data", "net", {"training": {"epochs": 20}})  # doctest: +SKIP
    >>> net["method"]  # config is the thesis network's  # doctest: +SKIP
    'thesis'
    """
    if _choose_method(method, config, resume, max_steps) == "choreography":
        dance_callback, bar = _progress_callback(progress, _dance_bar)
        try:
            summary: dict[str, Any] = _choreo._train_choreography(
                data_dir, out_dir, dance_callback
            )
            return summary
        finally:
            if bar is not None:
                bar.close()
    callback, bar = _progress_callback(progress, _loss_bar)
    try:
        summary = _choreo._train(data_dir, out_dir, config, callback, resume, max_steps)
        return summary
    finally:
        if bar is not None:
            bar.close()


def _choose_method(
    method: str | None, config: object, resume: bool, max_steps: int | None
) -> str:
    """``method``, or the one the thesis-only arguments imply (the facade decides, as for
    ``choreo train``); a ``ValueError`` for an unknown method or thesis-only arguments given to
    the choreography library."""
    thesis_only = [
        name
        for name, given in (
            ("config", config is not None),
            ("resume", bool(resume)),
            ("max_steps", max_steps is not None),
        )
        if given
    ]
    chosen: str = _choreo._training_method(method, thesis_only)
    return chosen


def _progress_callback(
    progress: bool | Callable[..., object], make_bar: Callable[[], _Bar]
) -> tuple[Callable[..., object] | None, _Bar | None]:
    if callable(progress):
        return progress, None
    if progress:
        bar = make_bar()
        return bar.update, bar
    return None, None


def _tqdm_class() -> Any:
    try:
        # Imported by name: tqdm is optional, and it ships no type stubs.
        return importlib.import_module("tqdm.auto").tqdm
    except ImportError:
        return None


class _Bar:
    def update(self, *report: Any) -> None:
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


def _loss_bar() -> _Bar:
    """The thesis network's bar: ``update(step, total, metrics)``, steps and losses."""
    if _tqdm_class() is not None:
        return _TqdmBar(unit="step", desc="train", text=_loss_text)
    return _TextBar(text=lambda metrics: " " + _loss_text(metrics))


def _dance_bar() -> _Bar:
    """The choreography library's bar: ``update(done, total)``, dances analysed."""
    if _tqdm_class() is not None:
        return _TqdmBar(unit="dance", desc="analyse", text=None)
    return _TextBar(text=lambda: " dances analysed")


class _TqdmBar(_Bar):
    """tqdm's bar: a widget in a notebook, a line in a terminal."""

    def __init__(self, unit: str, desc: str, text: Callable[..., str] | None) -> None:
        self._bar: Any = None
        self._unit = unit
        self._desc = desc
        self._text = text

    def update(self, *report: Any) -> None:
        done, total, *rest = report
        if self._bar is None:
            self._bar = _tqdm_class()(total=total, unit=self._unit, desc=self._desc)
        self._bar.total = total
        self._bar.n = done
        if self._text is not None:
            self._bar.set_postfix_str(self._text(*rest), refresh=False)
        self._bar.refresh()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


class _TextBar(_Bar):
    """One line on stderr, redrawn in place: ``[#####.....] 50/100 epoch 2/4 loss ...``."""

    WIDTH = 30

    def __init__(self, text: Callable[..., str]) -> None:
        self._drawn = False
        self._text = text

    def update(self, *report: Any) -> None:
        done, total, *rest = report
        filled = self.WIDTH * done // total if total > 0 else 0
        bar = "#" * filled + "." * (self.WIDTH - filled)
        sys.stderr.write(f"\r[{bar}] {done}/{total}{self._text(*rest)}")
        sys.stderr.flush()
        self._drawn = True

    def close(self) -> None:
        if self._drawn:
            sys.stderr.write("\n")
            sys.stderr.flush()

"""Progress of long runs on stderr: a live line on a terminal, plain lines in a pipe,
nothing with ``-q``.

:class:`Progress` writes ``[elapsed] message`` lines. While a run is active
(:func:`running`), the GA driver reports every generation to it
(:func:`report_generation`): on a terminal that rewrites one live status line (the unit
running, e.g. "MINI: ATC iteration 2 ...", the generation, the best objective and the
ETA of that GA solve); in a pipe a plain generation line at most every
:data:`PIPE_INTERVAL_S` seconds, so that a log never goes silent for long. A study run
inside another (bandwidth runs its concept studies) reuses the active progress, so its
clock does not restart.
"""

from __future__ import annotations

import contextlib
import shutil
import sys
import time
from collections.abc import Iterator, Mapping
from typing import Any, TextIO

PIPE_INTERVAL_S = 5.0
"""Least time between two plain generation lines in a pipe."""


class Progress:
    """Writes ``[elapsed] message`` lines to a stream unless quiet.

    Parameters
    ----------
    quiet : bool
        Print nothing.
    stream : TextIO, optional
        Defaults to ``sys.stderr``.
    """

    def __init__(self, quiet: bool = False, stream: TextIO | None = None):
        self.quiet = quiet
        self.stream = stream
        self._t0 = time.perf_counter()
        self._context = ""
        self._live = False
        self._last_plain = -PIPE_INTERVAL_S
        self._ga_start: float | None = None

    @property
    def _out(self) -> TextIO:
        return self.stream or sys.stderr

    @property
    def terminal(self) -> bool:
        """Whether the stream is a terminal (then the status line is rewritten in place)."""
        isatty = getattr(self._out, "isatty", None)
        return bool(isatty and isatty())

    def _elapsed(self) -> str:
        return f"[{time.perf_counter() - self._t0:7.1f} s]"

    def _clear_live(self) -> None:
        if self._live:
            self._out.write("\r\033[K")
            self._live = False

    def __call__(self, message: str) -> None:
        """Print ``message`` with the elapsed time; it becomes the live line's context."""
        self._context = message.split(": objective")[0][:60]
        if self.quiet:
            return
        self._clear_live()
        self._out.write(f"{self._elapsed()} {message}\n")
        self._out.flush()

    def generation(self, summary: Mapping[str, Any], max_gen: int) -> None:
        """Report one GA generation (``GADriver``'s per-generation summary)."""
        now = time.perf_counter()
        gen = int(summary["generation"])
        if gen <= 1 or self._ga_start is None:
            self._ga_start = now
        if self.quiet:
            return
        per_gen = (now - self._ga_start) / max(gen - 1, 1) if gen > 1 else 0.0
        eta = per_gen * max(max_gen - gen, 0)
        best = summary["best"]
        best_text = (f"{best:.6g}" if isinstance(best, float) else
                     "[" + ", ".join(f"{b:.3g}" for b in best[:4])
                     + (", ..." if len(best) > 4 else "") + "]")
        text = (f"{self._context} | GA generation {gen}/{max_gen}, best {best_text}, "
                f"feasible {summary['feasible']}/{summary['pop_size']}"
                + (f", ETA {eta:.0f} s" if gen > 1 else ""))
        self.status(text, last=gen >= max_gen)

    def status(self, text: str, last: bool = False) -> None:
        """Show ``text`` as the live status line (a terminal), or as a plain line at most
        every :data:`PIPE_INTERVAL_S` seconds (a pipe; always when ``last``).

        A worker process's progress (:class:`mdo_handling.parallel.local.Relay`) sends its
        status texts here, to the parent's progress.
        """
        if self.quiet:
            return
        now = time.perf_counter()
        if self.terminal:
            width = shutil.get_terminal_size((120, 20)).columns - 1
            self._out.write("\r\033[K" + f"{self._elapsed()} {text}"[:width])
            self._live = True
        elif now - self._last_plain >= PIPE_INTERVAL_S or last:
            self._out.write(f"{self._elapsed()} {text}\n")
            self._last_plain = now
        self._out.flush()

    def close(self) -> None:
        """End the live line (a newline-free status line would swallow the next output)."""
        if not self.quiet:
            self._clear_live()
            self._out.flush()


_ACTIVE: list[Progress] = []


def active() -> Progress | None:
    """The progress of the run in progress, if any."""
    return _ACTIVE[-1] if _ACTIVE else None


@contextlib.contextmanager
def running(quiet: bool = False) -> Iterator[Progress]:
    """The progress of a run: the active one (a study inside a study) or a new one."""
    outer = active()
    if outer is not None:
        yield outer
        return
    progress = Progress(quiet)
    _ACTIVE.append(progress)
    try:
        yield progress
    finally:
        _ACTIVE.pop()
        progress.close()


@contextlib.contextmanager
def using(progress: Progress) -> Iterator[Progress]:
    """Make ``progress`` the active one (a worker's relay to its parent) while inside."""
    _ACTIVE.append(progress)
    try:
        yield progress
    finally:
        _ACTIVE.pop()


def report_generation(summary: Mapping[str, Any], max_gen: int) -> None:
    """Hand one GA generation to the active progress (nothing outside a run)."""
    progress = active()
    if progress is not None:
        progress.generation(summary, max_gen)

"""A progress bar for long simulations, shown on a terminal only.

:func:`progress_callback` gives the solver a :class:`ProgressBar` for the span
``[start, end]``. Its :attr:`~ProgressBar.tick` is called with the current
time from the right-hand side. Until ``delay`` seconds of wall time have
passed it costs one call of the clock and one float comparison; after that
it draws a `tqdm <https://tqdm.github.io>`_ bar of the simulated time out of
the span, redrawn at most once every ``interval`` seconds. A solve that ends
sooner shows nothing, and ``tqdm`` is not even imported.

:func:`~bondgraph.simulate` makes one with ``progress=None`` (the default: on
when stderr is a terminal), ``True`` (always) or ``False`` (never).

Examples
--------
A fake clock that moves on 0.5 s at every reading:

>>> import io, itertools
>>> readings = itertools.count(0.0, 0.5)
>>> out = io.StringIO()
>>> with progress_callback(0.0, 4.0, True, clock=lambda: next(readings), file=out) as bar:
...     for t in (1.0, 2.0, 3.0, 4.0):
...         bar.tick(t)
>>> out.getvalue().splitlines()[-1].strip().split("| ")[-1].split(" [")[0]
't = 4 / 4 s'
>>> progress_callback(0.0, 4.0, False) is None
True
"""

from __future__ import annotations

import math
import sys
import time as _time
from collections.abc import Callable
from typing import IO, Any

__all__ = ["DELAY", "INTERVAL", "ProgressBar", "progress_callback", "wanted"]

#: Seconds of wall time before a bar appears: shorter solves show nothing.
DELAY = 1.0
#: Seconds of wall time between two redraws of the bar (about 10 a second).
INTERVAL = 0.1

_FORMAT = "{desc}: {percentage:3.0f}%|{bar}| t = {n:.4g} / {total:.4g} s [{elapsed}<{remaining}]"


def wanted(progress: bool | None) -> bool:
    """Whether to show progress: ``progress`` itself, or for None whether stderr is a terminal.

    Examples
    --------
    >>> wanted(True), wanted(False)
    (True, False)
    """
    if progress is not None:
        return bool(progress)
    stream = sys.stderr
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty is not None and isatty())
    except (ValueError, OSError):  # a closed or detached stream
        return False


class ProgressBar:
    """The progress of one solve over ``[start, end]``; see :func:`progress_callback`.

    Call :attr:`tick` (or the object itself) with the current simulated time,
    :meth:`close` when the solve ends (``completed=True`` moves the bar to the
    end of the span first). As a context manager it closes itself, completed
    when the block ends without an exception.
    """

    def __init__(
        self,
        start: float,
        end: float,
        *,
        description: str = "simulating",
        delay: float | None = None,
        interval: float | None = None,
        clock: Callable[[], float] | None = None,
        file: IO[str] | None = None,
    ) -> None:
        self.start = float(start)
        self.end = float(end)
        self.description = description
        self.interval = INTERVAL if interval is None else float(interval)
        self.clock: Callable[[], float] = _time.monotonic if clock is None else clock
        self.file = file
        self.bar: Any = None  # the tqdm bar, once shown
        self.latest = self.start  # the furthest time seen
        read = self.clock
        self.started = read()
        due = self.started + (DELAY if delay is None else float(delay))

        def tick(time: float) -> None:
            nonlocal due
            if read() < due:  # the hot path: one clock reading and one comparison
                return
            due = self._draw(time)

        def stop() -> None:
            nonlocal due
            due = math.inf

        self.tick: Callable[[float], None] = tick
        self._stop = stop

    def __call__(self, time: float) -> None:
        self.tick(time)

    def _draw(self, time: float) -> float:
        """Show or redraw the bar at ``time``; the clock reading of the next redraw."""
        self.latest = min(self.end, max(self.latest, float(time)))
        done = self.latest - self.start
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(
                total=self.end - self.start, desc=self.description, bar_format=_FORMAT,
                file=self.file if self.file is not None else sys.stderr, dynamic_ncols=True, leave=True,
            )
            self.bar.start_t -= max(0.0, self.clock() - self.started)  # its elapsed time: the whole solve's
        self.bar.n = done
        self.bar.refresh()
        return self.clock() + self.interval

    def close(self, completed: bool = False) -> None:
        """Stop, and close the bar if it is shown; ``completed`` draws it at the end of the span first."""
        self._stop()
        bar, self.bar = self.bar, None
        if bar is None:
            return
        if completed:
            self.latest = self.end
            bar.n = self.end - self.start
        bar.close()  # draws it a last time

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, kind: object, error: object, trace: object) -> None:
        self.close(completed=kind is None)


def progress_callback(
    start: float,
    end: float,
    progress: bool | None = None,
    *,
    description: str = "simulating",
    delay: float | None = None,
    interval: float | None = None,
    clock: Callable[[], float] | None = None,
    file: IO[str] | None = None,
) -> ProgressBar | None:
    """A progress bar for a solve over ``[start, end]``, or None when progress is off.

    Parameters
    ----------
    start, end : float
        The simulated span.
    progress : bool or None
        True: on; False: off; None: on when stderr is a terminal.
    description : str
        Written before the bar.
    delay : float, optional
        Seconds of wall time before the bar appears (default :data:`DELAY`, 1 s).
    interval : float, optional
        Seconds of wall time between redraws (default :data:`INTERVAL`, 0.1 s).
    clock : callable, optional
        The wall clock in seconds (default :func:`time.monotonic`).
    file : text stream, optional
        Where the bar is written (default: ``sys.stderr`` when it appears).
    """
    if not wanted(progress):
        return None
    return ProgressBar(
        start, end, description=description, delay=delay, interval=interval, clock=clock, file=file
    )

"""Running a case under a time limit and a memory limit, so that a case that runs away cannot hang the tests,
and counting the work a call does.

:func:`within` stops a call in this process after some seconds of wall time
(SIGALRM: the solvers return to Python at every step). :func:`run_cases`
runs cases in a fresh interpreter whose address space is capped with
``RLIMIT_AS``, each under :func:`within`, and returns what each one gave:
the error's class and attributes, or the values it returned, with its wall
time (to read in a failure, never to assert on) and the process's peak memory.

Both limits are hang guards, far above the time a case takes. How much work a
call does is told by :func:`counted`, which counts function calls: a busy
machine changes the time a call takes, never the calls it makes.
"""

from __future__ import annotations

import contextlib
import cProfile
import json
import os
import signal
import subprocess
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


class Work:
    """What :func:`counted` found: ``calls``, the number of function calls made in its block."""

    calls = 0


@contextlib.contextmanager
def counted() -> Iterator[Work]:
    """Count the function calls (Python functions and built-ins) made in the block.

    The same code on the same input makes the same calls, so a bound on the
    count, or the ratio of two counts, does not change with the load of the
    machine as a time does. Work done inside one C function (a regular
    expression, a big-integer power, a read) is one call: bound that by
    memory or by what the result says. Caches make a first call cost more
    than a second; warm them, or clear them, before counting.

    Examples
    --------
    >>> with counted() as work:
    ...     _ = [abs(x) for x in range(10)]
    >>> work.calls >= 10
    True
    """
    profile = cProfile.Profile()
    work = Work()
    profile.enable()
    try:
        yield work
    finally:
        profile.disable()
        work.calls = sum(entry.callcount for entry in profile.getstats())


class TookTooLongError(AssertionError):
    """The case ran past its time limit."""


@contextlib.contextmanager
def within(seconds: float) -> Iterator[None]:
    """Raise :class:`TookTooLongError` in the block after ``seconds`` of wall time."""

    def stop(signum: int, frame: object) -> None:
        raise TookTooLongError(f"still running after {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, stop)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


_RUNNER = textwrap.dedent(
    """
    import json, resource, signal, sys, time
    resource.setrlimit(resource.RLIMIT_AS, ({memory}, {memory}))

    class TookTooLong(Exception):
        pass

    def stop(signum, frame):
        raise TookTooLong()

    signal.signal(signal.SIGALRM, stop)
    {setup}
    CASES = {{}}
    def case(function):
        CASES[function.__name__] = function
        return function
    {cases}
    for name, function in CASES.items():
        start = time.perf_counter()
        outcome = {{}}
        signal.setitimer(signal.ITIMER_REAL, {seconds})
        try:
            outcome["value"] = function()
        except TookTooLong:
            outcome["error"] = "TookTooLong"
        except BaseException as error:
            outcome["error"] = type(error).__name__
            outcome["message"] = str(error)
            for key in ("budget", "limit", "needed", "detail"):
                if hasattr(error, key):
                    outcome[key] = getattr(error, key)
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        outcome["seconds"] = time.perf_counter() - start
        outcome["peak_bytes"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        print("CASE " + json.dumps({{name: outcome}}, default=str), flush=True)
    """
)


def run_cases(setup: str, cases: str, *, seconds: float, memory: int) -> dict[str, dict[str, Any]]:
    """Each ``@case`` function of ``cases`` (after ``setup``) in a fresh interpreter, by name.

    Each case may run ``seconds`` of wall time; the process may take
    ``memory`` bytes of address space (a case that asks for more gets a
    MemoryError). A case gives ``{"value": ...}`` or ``{"error": name,
    "message": ..., budget attributes}``, and ``seconds``, ``peak_bytes``.
    """
    code = _RUNNER.format(
        memory=int(memory), seconds=float(seconds), setup=textwrap.dedent(setup).strip(),
        cases=textwrap.dedent(cases).strip(),
    )
    environment = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    count = cases.count("@case")
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=environment,
        timeout=60 + count * (seconds + 5),
    )
    found: dict[str, dict[str, Any]] = {}
    for line in done.stdout.splitlines():
        if line.startswith("CASE "):
            found.update(json.loads(line[5:]))
    if not found:
        raise AssertionError(f"no case ran (exit {done.returncode}): {done.stderr[-2000:]}")
    return found

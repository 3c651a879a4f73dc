"""Helpers shared by the benchmark scripts: machine facts, workers, tables, targets.

Every measurement runs in a fresh Python process (a *worker*) so that one
size does not warm the caches of the next, a run that hangs can be stopped
with a timeout, and the peak memory of that run alone can be read from
``resource.getrusage``. A worker prints one line ``RESULT {json}`` per
finished phase, so whatever it finished before a timeout is kept.
"""

from __future__ import annotations

import json
import math
import os
import platform
import re
import resource
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
PREFIX = "RESULT "


# -- inside a worker ------------------------------------------------------------
def peak_memory_bytes() -> int:
    """Peak resident memory of this process so far, in bytes (``ru_maxrss``: KB on Linux, bytes on macOS)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(peak) if sys.platform == "darwin" else int(peak) * 1024


def peak_memory_mb() -> float:
    """Peak resident memory of this process so far, in MB (``ru_maxrss``)."""
    return peak_memory_bytes() / 2**20


def emit(phase: str, seconds: float | None, cpu: float | None = None, **extra: Any) -> None:
    """Print one result line for the parent process (wall-clock and CPU seconds)."""
    record = {"phase": phase, "seconds": seconds, "cpu": cpu, "rss_mb": round(peak_memory_mb(), 1), **extra}
    print(PREFIX + json.dumps(record), flush=True)


class Clock:
    """Wall-clock (``perf_counter``) and CPU (``process_time``) time since it was made."""

    def __init__(self) -> None:
        self.wall = time.perf_counter()
        self.cpu = time.process_time()

    def read(self) -> tuple[float, float]:
        return time.perf_counter() - self.wall, time.process_time() - self.cpu


def timed(phase: str, action: Callable[[], Any], **extra: Any) -> Any:
    """Run ``action``, report how long it took under ``phase``, return its value."""
    clock = Clock()
    value = action()
    wall, cpu = clock.read()
    emit(phase, wall, cpu, **extra)
    return value


# -- in the parent ----------------------------------------------------------------
@dataclass(frozen=True)
class RunResult:
    """What a worker reported: phase -> wall-clock seconds (and CPU seconds), notes, peak memory."""

    seconds: Mapping[str, float]
    extra: Mapping[str, Mapping[str, Any]]
    peak_mb: float
    status: str  # "ok", "timeout" or "error: ..."
    cpu: Mapping[str, float] = field(default_factory=dict)

    def clock(self, which: str) -> Mapping[str, float]:
        """``"wall"`` or ``"cpu"`` seconds per phase."""
        return self.cpu if which == "cpu" else self.seconds


EXCEPTION_LINE = re.compile(r"^[A-Za-z_][\w.]*(Error|Exception|Exit|Interrupt)\b")


def error_line(stderr: str, returncode: int) -> str:
    """The line of a worker's stderr that names its exception (else its last line, else the exit code).

    Examples
    --------
    >>> error_line("Traceback ...\\nValueError: bad n\\n  - detail\\n", 1)
    'ValueError: bad n'
    >>> error_line("", -9)
    'exit -9'
    """
    lines = [line for line in stderr.strip().splitlines() if line.strip()]
    named = [line for line in lines if EXCEPTION_LINE.match(line)]
    if named:
        return named[-1]
    return lines[-1] if lines else f"exit {returncode}"


def run_worker(
    command: Sequence[str],
    timeout: float,
    env: Mapping[str, str] | None = None,
    cwd: Path | None = None,
    replace_env: bool = False,
) -> RunResult:
    """Run a worker process and collect its ``RESULT`` lines; stop it after ``timeout`` s.

    ``env`` is added to this process's environment, or replaces it when
    ``replace_env`` is true; the worker runs in ``cwd`` (default: the
    repository root).
    """
    full_env = {} if replace_env else dict(os.environ)
    full_env.update(env or {})
    full_env.setdefault("MPLBACKEND", "Agg")
    process = subprocess.Popen(
        list(command), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=full_env,
        cwd=cwd or ROOT,
    )
    status = "ok"
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        out, err = process.communicate()
        status = "timeout"
    if status == "ok" and process.returncode != 0:
        status = f"error: {error_line(err, process.returncode)[:200]}"
    seconds: dict[str, float] = {}
    cpu: dict[str, float] = {}
    extra: dict[str, dict[str, Any]] = {}
    peak = 0.0
    for line in out.splitlines():
        if not line.startswith(PREFIX):
            continue
        record = json.loads(line[len(PREFIX):])
        phase = record.pop("phase")
        value = record.pop("seconds")
        used = record.pop("cpu", None)
        peak = max(peak, float(record.pop("rss_mb", 0.0)))
        if value is not None:
            seconds[phase] = float(value)
        if used is not None:
            cpu[phase] = float(used)
        if record:
            extra[phase] = record
    return RunResult(seconds, extra, peak, status, cpu)


def spawn_worker(script: Path, kind: str, timeout: float, **options: object) -> RunResult:
    """Run ``python script --worker kind --option value ...`` with the repository on the path.

    Every benchmark script has a hidden ``--worker`` entry point; this runs
    one worker of ``script`` in a fresh interpreter and collects what it
    reported within ``timeout`` seconds (see :func:`run_worker`).
    """
    command = [sys.executable, str(script), "--worker", kind]
    for name, value in options.items():
        command += [f"--{name.replace('_', '-')}", str(value)]
    return run_worker(command, timeout, env={"PYTHONPATH": str(ROOT)})


def best_of(runs: Iterable[RunResult]) -> RunResult:
    """Per phase the fastest of several runs (the least disturbed by other load)."""
    runs = list(runs)
    seconds: dict[str, float] = {}
    cpu: dict[str, float] = {}
    for run in runs:
        for phase, value in run.seconds.items():
            seconds[phase] = min(value, seconds.get(phase, math.inf))
        for phase, value in run.cpu.items():
            cpu[phase] = min(value, cpu.get(phase, math.inf))
    extra: dict[str, Mapping[str, Any]] = {}
    for run in runs:
        extra.update(run.extra)
    status = next((r.status for r in runs if r.status != "ok"), "ok")
    return RunResult(seconds, extra, max(r.peak_mb for r in runs), status, cpu)


def growth_exponent(sizes: Sequence[float], times: Sequence[float | None]) -> float | None:
    """``log(t2/t1) / log(n2/n1)`` over the two largest sizes that have a time.

    Examples
    --------
    >>> round(growth_exponent([10, 100, 1000], [0.01, 0.1, 1.0]), 3)
    1.0
    >>> growth_exponent([10, 100], [0.5, None]) is None
    True
    """
    pairs = [(n, t) for n, t in zip(sizes, times, strict=True) if t is not None and t > 0]
    if len(pairs) < 2:
        return None
    (n1, t1), (n2, t2) = sorted(pairs)[-2:]
    return math.log(t2 / t1) / math.log(n2 / n1)


def predict(sizes: Sequence[float], times: Sequence[float], size: float) -> float | None:
    """Extrapolate the time at ``size`` from the last two (exponent at least 1)."""
    exponent = growth_exponent(sizes, times)
    if exponent is None:
        return None
    last_n, last_t = sorted(zip(sizes, times, strict=True))[-1]
    return float(last_t * (size / last_n) ** max(exponent, 1.0))


def format_seconds(value: float | None) -> str:
    """Seconds with 3 significant digits, or a dash."""
    if value is None:
        return "-"
    if value >= 100:
        return f"{value:.0f}"
    if value >= 0.001:
        return f"{value:.3g}"
    return f"{value:.2e}"


def table(header: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    """A Markdown table (it also reads well as plain text)."""
    lines = [list(map(str, header))] + [[str(c) for c in row] for row in rows]
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]

    def render(line: Sequence[str]) -> str:
        return "| " + " | ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)) + " |"

    out = [render(lines[0]), "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
    return "\n".join(out + [render(line) for line in lines[1:]])


@dataclass(frozen=True)
class Target:
    """A performance target: ``measured <= limit``."""

    name: str
    limit: float
    measured: float | None
    unit: str = "s"
    note: str = ""

    @property
    def verdict(self) -> str:
        if self.measured is None:
            return "not measured"
        if self.measured <= self.limit:
            return "met"
        return f"MISSED ({self.measured / self.limit:.3g}x the limit)"

    def row(self) -> list[str]:
        shown = "-" if self.measured is None else f"{self.measured:.3g} {self.unit}".strip()
        return [self.name, f"<= {self.limit:g} {self.unit}".strip(), shown, self.verdict, self.note]


def targets_table(targets: Sequence[Target]) -> str:
    return table(["target", "limit", "measured", "verdict", "note"], [t.row() for t in targets])


# -- the machine --------------------------------------------------------------------
def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def memory_gb() -> float | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                return int(line.split()[1]) / 2**20
    except OSError:
        pass
    return None


def package_versions(names: Iterable[str]) -> dict[str, str]:
    from importlib import metadata

    found = {}
    for name in names:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    return found


def load_average() -> tuple[float, float, float]:
    """The 1, 5 and 15 minute load averages (NaN where the system does not report them)."""
    return os.getloadavg() if hasattr(os, "getloadavg") else (math.nan,) * 3


def load_text(load: Sequence[float]) -> str:
    """``load average (1, 5, 15 min): a b c``."""
    return f"load average (1, 5, 15 min): {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}"


BENCHMARK_PACKAGES = ("numpy", "sympy", "networkx", "scipy", "control", "PyYAML")
"""The packages whose versions every benchmark report gives."""


def machine_report() -> str:
    """nproc, CPU, RAM, load, Python and package versions, date: one block of text."""
    memory = memory_gb()
    load = load_average()
    versions = package_versions(BENCHMARK_PACKAGES)
    lines = [
        f"date: {time.strftime('%Y-%m-%d %H:%M:%S %Z')}",
        f"machine: {os.cpu_count()} CPUs ({cpu_model()}), "
        + (f"{memory:.1f} GB RAM" if memory else "RAM unknown"),
        load_text(load),
        f"python: {platform.python_version()} ({sys.executable})",
        "packages: " + ", ".join(f"{k} {v}" for k, v in versions.items()),
    ]
    return "\n".join(lines)

"""Shared settings of the tests, and the slow tier.

A test that takes a quarter of a second of CPU or more is marked ``slow``:
``pytest -m "not slow"`` runs the rest, the fast tier, in under a minute on
two cores; plain ``pytest`` runs everything. What counts is the CPU time of
the test, of its module fixtures' setup and of the processes it waits for,
as repeated runs of the whole suite and of the fast tier measure it (the
first test of a process to use a library also pays for its import: that is
not counted against it).

A test is marked where it is written (``@pytest.mark.slow``, or
``pytest.param(..., marks=pytest.mark.slow)`` for a slow parameter). Two
kinds of test cannot carry a decorator and are marked here: the users of a
module's slow fixtures (the module lists them in ``SLOW_FIXTURES``), and
the slow doctests of the package (:data:`SLOW_DOCTESTS`). A run of the fast
tier ends with the tests it ran that took over half a second of wall time:
candidates to mark.
"""

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
sys.path.insert(0, str(Path(__file__).resolve().parent))
os.environ.setdefault("MPLBACKEND", "Agg")

SLOW_SECONDS = 0.5
"""The closing list of a fast run names the tests that took longer (wall time, which load lengthens)."""

#: Slow doctests of the package, by their names.
SLOW_DOCTESTS = frozenset({
    "bondgraph.tilt.reproduction.reproduce",  # reproduces every table of the paper
    "bondgraph.simulation.solvers",  # simulates three times, once over 600 s
})


@pytest.fixture
def models_dir() -> Path:
    return MODELS


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark ``slow`` the users of a module's slow fixtures and the slow doctests."""
    for item in items:
        slow_fixtures = getattr(getattr(item, "module", None), "SLOW_FIXTURES", ())
        if set(slow_fixtures) & set(getattr(item, "fixturenames", ())) or item.name in SLOW_DOCTESTS:
            item.add_marker(pytest.mark.slow)


_SECONDS: dict[str, float] = {}


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    _SECONDS[report.nodeid] = _SECONDS.get(report.nodeid, 0.0) + report.duration


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter, exitstatus: int, config: pytest.Config) -> None:
    """In a run of the fast tier, name the tests that took more than :data:`SLOW_SECONDS` (setup included)."""
    if "not slow" not in (config.option.markexpr or ""):
        return
    over = sorted(((seconds, name) for name, seconds in _SECONDS.items() if seconds > SLOW_SECONDS), reverse=True)
    if over:
        terminalreporter.section(f"{len(over)} tests of the fast tier took over {SLOW_SECONDS:g} s of wall time")
        for seconds, name in over[:10]:
            terminalreporter.write_line(f"{seconds:6.2f} s  {name}")
        terminalreporter.write_line("(the first test of a process to use a library pays for its import, and a busy "
                                    "machine lengthens every test: mark one slow if it takes as long on its own)")

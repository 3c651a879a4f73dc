"""The progress bar of long simulations: shown late, throttled, closed, never changing a result."""

import io
import sys

import numpy as np
import pytest

from bondgraph import BondGraph, BondGraphError, derive_equations, load_model, simulate
from bondgraph.simulation import progress
from bondgraph.simulation.progress import ProgressBar, progress_callback, wanted


class FakeClock:
    """A wall clock that moves on ``step`` seconds at every reading."""

    def __init__(self, step: float) -> None:
        self.now = 0.0
        self.step = step
        self.readings = 0

    def __call__(self) -> float:
        self.readings += 1
        self.now += self.step
        return self.now


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def rlc():
    return derive_equations(load_model("rlc_series"))


@pytest.fixture
def at_once(monkeypatch):
    """Every simulation shows its bar from the first evaluation, redrawn at every one."""
    monkeypatch.setattr(progress, "DELAY", 0.0)
    monkeypatch.setattr(progress, "INTERVAL", 0.0)


# -- the helper ---------------------------------------------------------------------
def test_the_bar_appears_after_the_delay_and_reaches_the_end_of_the_span():
    out = io.StringIO()
    clock = FakeClock(0.25)
    bar = progress_callback(0.0, 10.0, True, clock=clock, file=out, delay=1.0, interval=0.0)
    assert isinstance(bar, ProgressBar)
    bar.tick(1.0)
    bar.tick(2.0)  # 0.5 s of wall time so far: nothing yet, not even a bar
    assert bar.bar is None and out.getvalue() == ""
    for time in (3.0, 4.0, 5.0):
        bar.tick(time)
    assert bar.bar is not None and "t = 5 / 10 s" in out.getvalue()
    bar.close(completed=True)
    frames = out.getvalue().split("\r")
    assert "t = 10 / 10 s" in frames[-1] and "100%" in frames[-1] and out.getvalue().endswith("\n")


def test_a_short_solve_shows_nothing():
    out = io.StringIO()
    with progress_callback(0.0, 1.0, True, clock=FakeClock(1e-3), file=out) as bar:
        for time in np.linspace(0.0, 1.0, 100):
            bar.tick(time)
    assert bar.bar is None and out.getvalue() == ""


def test_redraws_are_throttled_to_the_interval():
    out = io.StringIO()
    clock = FakeClock(0.01)  # 100 readings a second of fake wall time
    with progress_callback(0.0, 1.0, True, clock=clock, file=out, delay=0.0, interval=0.1) as bar:
        for time in np.linspace(0.0, 1.0, 1000):  # ~10 s of fake wall time
            bar.tick(time)
    redraws = out.getvalue().count("t = ")
    assert 50 <= redraws <= 110  # about 10 a second, plus the first and the last frame


def test_the_bar_never_goes_back_nor_past_the_end():
    out = io.StringIO()
    bar = progress_callback(0.0, 2.0, True, clock=FakeClock(1.0), file=out, delay=0.0, interval=0.0)
    for time in (1.5, 1.2, 7.0):  # a rejected step, then a time past the end
        bar.tick(time)
    assert [frame for frame in out.getvalue().split("\r") if "t = 1.2 " in frame] == []
    assert bar.latest == 2.0
    bar.close()


def test_an_error_closes_the_bar_where_it_was():
    out = io.StringIO()
    with pytest.raises(RuntimeError), progress_callback(
        0.0, 10.0, True, clock=FakeClock(1.0), file=out, delay=0.0
    ) as bar:
        bar.tick(3.0)
        raise RuntimeError("solver failed")
    assert bar.bar is None and out.getvalue().endswith("\n")
    assert "t = 3 / 10 s" in out.getvalue() and "100%" not in out.getvalue()
    bar.tick(5.0)  # closed: a late call draws nothing
    assert "t = 5" not in out.getvalue()


def test_off_means_no_bar_at_all():
    assert progress_callback(0.0, 1.0, False) is None


def test_automatic_is_on_for_a_terminal_only(monkeypatch):
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    assert not wanted(None) and progress_callback(0.0, 1.0) is None
    monkeypatch.setattr(sys, "stderr", Terminal())
    assert wanted(None) and progress_callback(0.0, 1.0) is not None
    monkeypatch.setattr(sys, "stderr", None)
    assert not wanted(None)


# -- in simulate ----------------------------------------------------------------------
def test_simulate_with_progress_draws_the_span_on_stderr(at_once, capsys):
    result = simulate(rlc(), 5.0, u={"u_V": "sin(3*t)"}, progress=True)
    err = capsys.readouterr().err
    assert result.method == "RK45"
    last = err.rstrip("\n").split("\r")[-1]
    assert "simulating rlc_series (RK45)" in last and "t = 5 / 5 s" in last and "100%" in last
    assert err.endswith("\n")


def test_simulate_without_progress_writes_nothing(at_once, capsys):
    simulate(rlc(), 5.0, u={"u_V": "sin(3*t)"}, progress=False)
    simulate(rlc(), 5.0, u={"u_V": "sin(3*t)"})  # automatic: stderr is captured, not a terminal
    assert capsys.readouterr().err == ""


def test_simulate_shows_progress_on_a_terminal_by_default(at_once, monkeypatch):
    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    simulate(rlc(), 5.0, u={"u_V": "sin(3*t)"})
    assert "t = 5 / 5 s" in terminal.getvalue()


@pytest.mark.slow
def test_simulate_gives_the_same_result_with_and_without_progress(at_once, capsys):
    eqs = derive_equations(load_model("rlc_series"))
    for options in ({}, {"method": "Radau"}, {"t_eval": np.linspace(0.0, 5.0, 11)}):
        shown = simulate(eqs, 5.0, u={"u_V": "sin(3*t)"}, progress=True, **options)
        quiet = simulate(eqs, 5.0, u={"u_V": "sin(3*t)"}, progress=False, **options)
        for name in ("t", "x", "u", "y"):
            assert np.array_equal(getattr(shown, name), getattr(quiet, name)), (options, name)
        assert shown.stats == quiet.stats and shown.method == quiet.method
    assert "t = 5 / 5 s" in capsys.readouterr().err


@pytest.mark.slow
def test_a_blow_up_closes_the_bar_short_of_the_end(at_once, capsys):
    # d(L1.p)/dt = L1.p^2 from 1: L1.p = 1/(1 - t) blows up at t = 1.
    bg = BondGraph("blow").add("S", "MSe", value="L1.p**2").add("J", "1").add("L1", "I", value=1.0)
    bg.connect("S", "J")
    bg.connect("J", "L1")
    with pytest.raises(BondGraphError, match=r"blew up|failed"):
        simulate(derive_equations(bg), 2.0, x0={"L1.p": 1.0}, progress=True)
    err = capsys.readouterr().err
    assert "simulating blow" in err and err.endswith("\n") and "t = 2 / 2 s" not in err


def test_the_exact_linear_response_shows_no_bar(at_once, capsys):
    assert simulate(rlc(), 5.0, u={"u_V": 1.0}, progress=True).method == "control"
    assert capsys.readouterr().err == ""

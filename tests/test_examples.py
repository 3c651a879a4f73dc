"""The example scripts run and give the values worked out by hand."""

import math
from pathlib import Path

import numpy as np
import pytest
from helpers import module_from_file

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def run(name):
    return module_from_file(EXAMPLES / f"{name}.py", name).main()


def test_rlc_example(capsys):
    found = run("rlc_circuit")
    zeta = 2 / math.sqrt(20)  # s^2 + 4 s + 20
    want = 100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    assert found["overshoot"] == pytest.approx(want, rel=2e-3)
    assert abs(found["final"] - (1 - math.exp(-10) * (math.cos(20) + 0.5 * math.sin(20)))) < 1e-5


@pytest.mark.slow
def test_quarter_car_example(capsys):
    found = run("quarter_car")
    assert abs(found["wheel_hop_hz"] - 62.280640035316 / (2 * math.pi)) < 1e-6


def test_tilt_example(capsys):
    found = run("tilt_mechanism")
    eig = found["tilt_mechanism_paper"]
    assert np.round(eig[2].real, 4) == -70.1949
    assert len(found["tilt_mechanism_rigid"]) == 2


@pytest.mark.parametrize("name", ["rlc_circuit", pytest.param("quarter_car", marks=pytest.mark.slow), "tilt_mechanism"])
def test_no_example_prints_nan_or_inf(name, capsys):
    import re

    run(name)
    printed = capsys.readouterr().out
    assert printed.strip()
    assert not re.search(r"\b(nan|inf)\b", printed, flags=re.IGNORECASE), printed

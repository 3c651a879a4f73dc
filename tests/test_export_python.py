"""Standalone Python: the exported module runs where only numpy can be imported, and matches the engine."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import module_from_file
from test_export_c import MODELS, SCALES, close, equations

import bondgraph as bgt

#: Run in a fresh interpreter without site-packages (-I -S): the standard library, numpy and the module only.
RUNNER = r"""
import json, sys
sys.path[:0] = [sys.argv[1], sys.argv[2]]
import model
assert "sympy" not in sys.modules and "bondgraph" not in sys.modules, sorted(sys.modules)
for name in ("sympy", "bondgraph", "scipy"):
    try:
        __import__(name)
    except ImportError:
        pass
    else:
        raise SystemExit(f"{name} could be imported: the sandbox is not closed")
out = []
for t, x, u in json.loads(sys.stdin.read()):
    out.append([model.rhs(t, x, u).tolist(), model.outputs(t, x, u).tolist(), model.jacobian(t, x, u).tolist()])
doubled = {name: 2 * v for name, v in model.PARAMETERS.items()}
out.append(model.rhs(0.0, [0.1] * len(model.STATES), None, doubled).tolist())
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def numpy_only(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder holding numpy (linked) and nothing else that can be imported."""
    folder = tmp_path_factory.mktemp("numpy_only")
    package = Path(np.__file__).resolve().parent
    for name in (package.name, package.name + ".libs"):
        if (package.parent / name).exists():
            (folder / name).symlink_to(package.parent / name)
    return folder


@pytest.mark.parametrize("name", [pytest.param(n, marks=[pytest.mark.slow] if n == "cubic_loop" else [])
                                  for n in MODELS])
def test_the_module_needs_numpy_only_and_matches_the_numeric_model(
    name: str, numpy_only: Path, tmp_path: Path
) -> None:
    eqs = equations(name)
    (path,) = bgt.export_code(eqs, tmp_path / "model.py")
    text = path.read_text()
    assert "import sympy" not in text and "bondgraph" not in text.split('"""', 2)[2]
    rng = np.random.default_rng(3)
    n, m = len(eqs.states), len(eqs.inputs)
    points = [(float(rng.uniform(0, 2)), (rng.normal(size=n) * SCALES[name]).tolist(), rng.normal(size=m).tolist())
              for _ in range(20)]
    done = subprocess.run([sys.executable, "-I", "-S", "-c", RUNNER, str(tmp_path), str(numpy_only)],
                          input=json.dumps(points), capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode == 0, done.stderr
    results = json.loads(done.stdout)
    model = eqs.numeric()
    for (t, x, u), (rhs, outputs, jacobian) in zip(points, results[:-1]):
        arguments = (t, np.array(x), np.array(u) if m else None)
        close(rhs, model.rhs(*arguments))
        close(outputs, model.output(*arguments))
        close(np.array(jacobian), model.jacobian(*arguments))
    doubled = eqs.numeric({s.name: 2 * v for s, v in eqs.parameters.items()})
    close(results[-1], doubled.rhs(0.0, np.full(n, 0.1), np.zeros(m) if m else None))


def test_the_module_imports_as_python_and_names_its_quantities(tmp_path: Path) -> None:
    eqs = equations("cubic_loop")
    (path,) = bgt.export_code(eqs, tmp_path / "cubic.py")
    module = module_from_file(path, "cubic")
    assert eqs.states == module.STATES and eqs.outputs == module.OUTPUTS
    assert module.UNITS == {"L1.p": "V s", "C1.q": "C", "E": "V", "Rn.f": "A", "C1.e": "V", "L1.f": "A"}
    assert list(module.PARAMETERS) == [s.name for s in eqs.parameters]
    assert module.solve_loops(0.0, [0.0, 2.0]) == pytest.approx([1.0], rel=1e-12)  # q = R1 i + a i^3 at i = 1
    with pytest.raises(KeyError, match="not a parameter"):
        module.rhs(0.0, [0.0, 0.0], [0.0], {"nothing": 1.0})

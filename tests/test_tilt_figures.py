"""The paper's step-response figures (bondgraph.tilt.figures): six valid PNG files."""

from __future__ import annotations

import struct
import subprocess
import sys
from pathlib import Path

import pytest

from bondgraph.tilt import paper_figures, reproduce
from bondgraph.tilt.figures import FIGURES

ROOT = Path(__file__).resolve().parent.parent
SIGNATURE = b"\x89PNG\r\n\x1a\n"
SLOW_FIXTURES = ("written",)  # marks its users slow (tests/conftest.py): it reproduces the paper and draws it
NAMES = [
    "fig06_gain_conventional.png",
    "fig08_pd_conventional.png",
    "fig13_gain_bond_graph.png",
    "fig15_pd_bond_graph.png",
    "fig16_gain_comparison.png",
    "fig17_pd_comparison.png",
]


def png_size(data: bytes) -> tuple[int, int]:
    """Width and height from the IHDR chunk, after checking the signature and chunk type."""
    assert data[:8] == SIGNATURE
    length, kind = struct.unpack(">I4s", data[8:16])
    assert kind == b"IHDR" and length == 13
    width, height = struct.unpack(">II", data[16:24])
    return width, height


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    folder = tmp_path_factory.mktemp("figures") / "nested" / "folder"  # created by paper_figures
    return paper_figures(folder, reproduce())


def test_six_files_named_as_the_paper(written):
    assert [p.name for p in written] == NAMES
    assert [f.file for f in FIGURES] == NAMES
    assert all(p.is_file() for p in written)


def test_each_file_is_a_valid_png(written):
    for path in written:
        data = path.read_bytes()
        width, height = png_size(data)
        assert width >= 600 and height >= 400, path.name
        assert data.rstrip(b"\x00")[-8:-4] == b"IEND", path.name
        assert len(data) > 10_000, path.name  # a drawing, not an empty canvas


def test_comparison_figures_are_taller(written):
    sizes = {p.name: png_size(p.read_bytes()) for p in written}
    # fig. 17 compares three loops: more legend entries than fig. 6
    assert sizes["fig17_pd_comparison.png"][1] > sizes["fig06_gain_conventional.png"][1]


@pytest.mark.slow
def test_importing_does_not_import_matplotlib():
    code = (
        "import sys, bondgraph.tilt, bondgraph.tilt.figures; "
        "sys.exit(1 if 'matplotlib' in sys.modules else 0)"
    )
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env={"PYTHONPATH": str(ROOT)},
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr

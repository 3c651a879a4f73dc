"""The notebook display of StateEquations is one valid LaTeX display (MathJax and KaTeX show it)."""

import io
import re

import pytest

import bondgraph
from bondgraph import derive_equations, load_model

MODELS = ["rlc_series", "tilt_mechanism", "pendulum"]


def chain(n: int) -> bondgraph.BondGraph:
    """A source driving n C/I cells: more than DENSE_LIMIT states, so A is written entry by entry."""
    bg = bondgraph.BondGraph("chain").add("S", "Se", input="u")
    previous = "S"
    for k in range(n):
        junction = f"J{k}"
        bg.add(junction, "1" if k % 2 == 0 else "0")
        bg.add(f"X{k}", "I" if k % 2 == 0 else "C", value=1.0 + k)
        bg.connect(previous, junction)
        bg.connect(junction, f"X{k}")
        previous = junction
    bg.add("R", "R", value=2.0).connect(previous, "R")
    return bg


def displays() -> list[tuple[str, str]]:
    shown = []
    for name in MODELS:
        for coordinates in ("energy", "coenergy"):
            eqs = derive_equations(load_model(name), coordinates=coordinates)
            shown.append((f"{name}/{coordinates}", eqs._repr_latex_()))
    eqs = derive_equations(chain(2 * bondgraph.render.latex.DENSE_LIMIT))
    shown.append(("chain", eqs._repr_latex_()))
    return shown


DISPLAYS = displays()
IDS = [name for name, _ in DISPLAYS]
SLOW_DISPLAYS = ("chain", "tilt_mechanism")  # more than half a second to render every row


def top_level_split(text: str, separator: str) -> list[str]:
    """``text`` split on ``separator`` outside every ``\\begin{..}``/``\\end{..}`` and every brace."""
    parts, depth, start, i = [], 0, 0, 0
    while i < len(text):
        if text.startswith("\\begin{", i) or (text[i] == "{" and text[i - 1 : i] != "\\"):
            depth += 1
        elif text.startswith("\\end{", i) or (text[i] == "}" and text[i - 1 : i] != "\\"):
            depth -= 1
        if depth == 0 and text.startswith(separator, i):
            parts.append(text[start:i])
            i += len(separator)
            start = i
            continue
        i += 1
    parts.append(text[start:])
    return parts


def body(display: str) -> str:
    """What is between the one pair of ``$$``, without the outer ``aligned`` environment."""
    inner = display[2:-2].strip()
    assert inner.startswith("\\begin{aligned}") and inner.endswith("\\end{aligned}")
    return inner[len("\\begin{aligned}") : -len("\\end{aligned}")]


@pytest.mark.parametrize("display", [d for _, d in DISPLAYS], ids=IDS)
def test_one_display_with_balanced_delimiters(display):
    assert display.startswith("$$") and display.endswith("$$")
    assert display.count("$$") == 2 and display.count("$") == 4
    inner = display[2:-2]
    assert "\\[" not in inner and "\\]" not in inner
    assert "\\(" not in inner and "\\)" not in inner
    assert "\\begin{equation" not in inner and "\\begin{align}" not in inner
    # environments nest properly
    stack = []
    for kind, env in re.findall(r"\\(begin|end)\{([^}]*)\}", inner):
        if kind == "begin":
            stack.append(env)
        else:
            assert stack and stack.pop() == env, (env, stack)
    assert stack == []
    # braces balance (ignoring escaped ones) and never close more than they opened
    depth = 0
    for i, char in enumerate(inner):
        if char in "{}" and inner[i - 1 : i] != "\\":
            depth += 1 if char == "{" else -1
            assert depth >= 0
    assert depth == 0
    # \left and \right pair up
    assert len(re.findall(r"\\left\b", inner)) == len(re.findall(r"\\right\b", inner))
    # exactly one aligned block, at the top
    assert inner.count("\\begin{aligned}") == 1 and inner.strip().startswith("\\begin{aligned}")


@pytest.mark.parametrize("name", MODELS)
def test_display_is_the_documented_latex_in_dollars(name):
    eqs = derive_equations(load_model(name))
    text = eqs.latex()
    assert eqs._repr_latex_() == "$$" + text + "$$"
    assert text.startswith("\\begin{aligned}\n") and text.endswith("\n\\end{aligned}")
    rows = top_level_split(body("$$" + text + "$$"), "\\\\")
    # a row per state and output, then one per matrix that exists
    assert len(rows) == eqs.order + len(eqs.outputs) + len(eqs.residuals) + sum(
        1 for row in rows if re.match(r"\s*[ABCD] &[=\\]", row)
    )
    assert all(row.count("&") - row.count("\\&") >= 1 for row in rows)


def test_standalone_document_holds_the_same_block():
    eqs = derive_equations(load_model("rlc_series"))
    document = eqs.latex(standalone=True)
    assert "\\[\n" + eqs.latex() + "\n\\]" in document
    assert document.count("\\[") == 1 and "\\usepackage{amsmath}" in document


@pytest.mark.parametrize("display", [pytest.param(d, marks=[pytest.mark.slow] if name.startswith(SLOW_DISPLAYS) else [])
                                     for name, d in DISPLAYS], ids=IDS)
def test_every_row_renders_with_mathtext(display):
    """mathtext has no ``aligned`` or ``matrix``: render each cell of each row on its own.

    Rows holding a matrix environment are left to the balance test above.
    """
    mathtext = pytest.importorskip("matplotlib.mathtext")
    rendered = 0
    for row in top_level_split(body(display), "\\\\"):
        if "\\begin{" in row:
            continue
        for cell in top_level_split(row, "&"):
            cell = cell.strip()
            if not cell:
                continue
            buffer = io.BytesIO()
            mathtext.math_to_image(f"${cell}$", buffer, dpi=40, format="png")
            assert buffer.getvalue()[:8] == b"\x89PNG\r\n\x1a\n"
            rendered += 1
    assert rendered >= 2

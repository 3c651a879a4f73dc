"""Hostile model files: each is refused quickly, in bounded memory, with no side effect.

A model file may come from anyone. None of these may run code, write a file,
import a module, do more work than reading the most nodes a file may hold
(counted in function calls, which a busy machine does not change), or hold on
to more than a couple of hundred megabytes while being refused.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import tracemalloc
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import yaml
from limits import counted

from bondgraph import ModelFileError, load, loads
from bondgraph.io import yamlsafe

ROOT = Path(__file__).resolve().parent.parent
SENTINEL = "bg_hostile_sentinel"
CALLS = 40 * yamlsafe.MAX_NODES
"""The most function calls a refusal may make: reading a file of the most nodes allowed takes about
17 a node (850 000 for the floods below); a billion laughs expanded would take billions."""
MEGABYTES = 200

GOOD = """\
elements:
  - {name: V, type: Se, input: u}
  - {name: J, type: "1"}
  - {name: R1, type: R, value: 2.0}
bonds: [[V, J], [J, R1]]
"""


def law(text: str) -> str:
    """A model whose resistor law is ``text``."""
    quoted = json.dumps(text)
    return f"elements:\n  - {{name: J, type: '1'}}\n  - {{name: R1, type: R, law: {quoted}}}\n" \
           f"  - {{name: R2, type: R, value: 1.0}}\nbonds: [[J, R1], [J, R2]]\n"


def tags(target: Path) -> dict[str, str]:
    """YAML that would build Python objects, run commands or import modules, if it were trusted."""
    touch = json.dumps(f"touch {target}")
    return {
        "apply os.system": f"elements: !!python/object/apply:os.system [{touch}]\nbonds: []\n",
        "apply in a value": f"elements:\n  - {{name: R1, type: R, value: !!python/object/apply:os.system [{touch}]}}\n",
        "name": "elements: !!python/name:os.system\nbonds: []\n",
        "module": f"elements: !!python/module:{SENTINEL}\nbonds: []\n",
        "object new": f"bonds: !!python/object/new:{SENTINEL}.Boom []\nelements: []\n",
        "object": f"elements: !!python/object:{SENTINEL}.Boom {{x: 1}}\nbonds: []\n",
        "sentinel apply": f"elements: !!python/object/apply:{SENTINEL}.boom []\nbonds: []\n",
        "subprocess": f"x: !!python/object/apply:subprocess.check_output [[touch, {json.dumps(str(target))}]]\n",
        "tag directive": f"%TAG !p! tag:yaml.org,2002:python/\n---\nelements: !p!object/apply:os.system [{touch}]\n",
        "tag on a key": f"!!python/object/apply:os.system [{touch}]: 1\n",
        "local tag": "elements: !custom [1]\nbonds: []\n",
        "binary": "elements: !!binary aGVsbG8=\nbonds: []\n",
        "set": "elements: !!set {a, b}\nbonds: []\n",
    }


def billion_laughs() -> str:
    rows = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    rows += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, 10)]
    return "\n".join(rows) + "\nelements: *a9\nbonds: []\n"


def quadratic_blowup() -> str:
    """One long scalar repeated by aliases: bounded by the node count, not by the text."""
    return "a: &a " + "x" * 10_000 + "\nbonds:\n" + "  - *a\n" * 60_000


BOMBS: dict[str, Callable[[], str]] = {
    "billion laughs": billion_laughs,
    "quadratic blowup": quadratic_blowup,
    "nested lists": lambda: "[" * 100_000 + "]" * 100_000,
    "nested mappings": lambda: "{a: " * 100_000 + "1" + "}" * 100_000,
    "nested block lists": lambda: "- " * 100_000 + "x\n",
    "nested block mappings": lambda: "".join(" " * i + "a:\n" for i in range(1_500)),
    "nested lists in a value": lambda: "elements: " + "[" * 100_000 + "]" * 100_000 + "\nbonds: []\n",
    "many nodes": lambda: "bonds:\n" + "  - 1\n" * (yamlsafe.MAX_NODES + 10),
    "many nodes in flow style": lambda: "bonds: [\n" + "1, 1, 1, 1, 1,\n" * (yamlsafe.MAX_NODES // 5 + 10) + "]\n",
    "one long line": lambda: "bonds: [" + ",".join(["1"] * 20_000) + "]\n",
    "100 kB name": lambda: GOOD.replace("R1", "R" * 100_000),
    "100 kB expression": lambda: law("q+" * 50_000 + "q"),
    "100 kB key": lambda: "k" * 100_000 + ": 1\n" + GOOD,
    "100 kB description": lambda: "description: " + "word " * 20_000 + "\n" + GOOD,
    "100 kB folded description": lambda: "description: >\n" + "  word word word\n" * 6_000 + GOOD,
    "huge integer": lambda: GOOD.replace("2.0", "9" * 100_000),
    "huge hex integer": lambda: GOOD.replace("2.0", "0x" + "f" * 5_000),
    "many documents": lambda: "---\na: 1\n" * 10_000,
    "control characters": lambda: GOOD + "notes: \x00\x01\x02\n",
}

SLOW_BOMBS = {"quadratic blowup", "many nodes", "many nodes in flow style", "100 kB folded description"}
"""The bombs that take more than half a second with one of the parsers (the floods read 50 000 nodes)."""

EXPRESSIONS = {
    "__import__": "__import__('os').system('touch x')",
    "lambda": "lambda: 0",
    "class of a tuple": "().__class__",
    "attribute access": "x.__class__",
    "attribute access after a call": "sin(q).real",
    "dunder name": "__builtins__",
    "power tower": "9**9**9**9",
    "huge power": "10**10**10",
    "long expression": "q+" * 1_500 + "q",
    "deep parentheses": "(" * 1_000 + "q" + ")" * 1_000,
    "eval": "eval('1')",
    "subscript": "q[0]",
    "string": "'abc'",
    "comparison": "q == 1",
    "semicolon": "q; import os",
    "walrus": "(x := 1)",
    "huge literal": "1e999999",
    "keyword": "import",
}


# -- measuring ------------------------------------------------------------------------------
def refused(text: str | bytes, *, where: str = "hostile.yaml") -> tuple[ModelFileError, int, float]:
    """Load ``text`` twice: the function calls it makes, then the peak megabytes under tracemalloc."""
    with counted() as work, pytest.raises(ModelFileError) as caught:
        loads(text, path=where)  # type: ignore[arg-type]
    tracemalloc.start()
    try:
        with pytest.raises(ModelFileError):
            loads(text, path=where)  # type: ignore[arg-type]
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return caught.value, work.calls, peak / 1e6


def assert_refused_safely(text: str | bytes) -> ModelFileError:
    error, calls, megabytes = refused(text)
    assert calls < CALLS, f"made {calls} function calls"
    assert megabytes < MEGABYTES, f"peak {megabytes:.0f} MB"
    assert len(str(error)) < 5_000, "the message stays short"
    assert all(p.startswith("hostile.yaml line ") for p in error.problems), error.problems
    return error


@pytest.fixture(params=["C", "pure Python"])
def parser(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> Iterator[str]:
    """Run with the C YAML parser (when installed) and with PyYAML's own."""
    if request.param == "C":
        if not hasattr(yaml, "CSafeLoader"):
            pytest.skip("the C YAML parser is not installed")
        monkeypatch.setattr(yamlsafe, "_PARSER", yaml.CSafeLoader)
    else:
        monkeypatch.setattr(yamlsafe, "_PARSER", yaml.SafeLoader)
    yield request.param


@pytest.fixture
def sandbox(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A working directory holding a module that leaves a mark if anything imports it."""
    (tmp_path / f"{SENTINEL}.py").write_text(
        textwrap.dedent(
            f"""
            from pathlib import Path
            Path({str(tmp_path / 'imported')!r}).write_text("imported")
            def boom(*args):
                Path({str(tmp_path / 'called')!r}).write_text("called")
            class Boom:
                def __init__(self, *args, **kwargs):
                    boom()
            """
        )
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.chdir(tmp_path)
    sys.modules.pop(SENTINEL, None)
    yield tmp_path
    sys.modules.pop(SENTINEL, None)


# -- YAML that would run code ------------------------------------------------------------
@pytest.mark.parametrize("case", list(tags(Path("x"))))
def test_tags_that_build_python_objects_are_refused(case: str, sandbox: Path, parser: str) -> None:
    target = sandbox / "pwned"
    before = sorted(p.name for p in sandbox.iterdir())
    modules = set(sys.modules)
    error = assert_refused_safely(tags(target)[case])
    assert "tag" in str(error) or "not valid YAML" in str(error)
    assert not target.exists()
    assert not (sandbox / "imported").exists() and not (sandbox / "called").exists()
    assert SENTINEL not in sys.modules
    assert sorted(p.name for p in sandbox.iterdir()) == before
    assert not {"subprocess", "pty", "ctypes", "socket"} & (set(sys.modules) - modules)


@pytest.mark.slow
def test_a_fresh_process_imports_nothing_new_and_writes_nothing(tmp_path: Path) -> None:
    """In a clean interpreter: the hostile files add no module to sys.modules and no file."""
    cases = [*tags(tmp_path / "pwned").values(), billion_laughs(), *(law(e) for e in EXPRESSIONS.values())]
    (tmp_path / "cases.json").write_text(json.dumps(cases))
    script = textwrap.dedent(
        f"""
        import json, sys
        sys.path.insert(0, {str(tmp_path)!r})
        import bondgraph
        from bondgraph import ModelFileError, loads
        loads({GOOD!r})
        bondgraph.derive_equations(loads({GOOD!r}))
        def run():
            outcomes = []
            for text in json.load(open("cases.json")):
                try:
                    loads(text)
                    outcomes.append("loaded")
                except ModelFileError:
                    outcomes.append("refused")
            return outcomes
        before = set(sys.modules)
        first = run()
        middle = set(sys.modules)
        second = run()
        print(json.dumps({{"first": sorted(middle - before), "second": sorted(set(sys.modules) - middle),
                          "outcomes": first + second}}))
        """
    )
    (tmp_path / f"{SENTINEL}.py").write_text("open('imported', 'w').write('x')\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    before = sorted(p.name for p in tmp_path.iterdir())
    done = subprocess.run(
        [sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout.strip().splitlines()[-1])
    # the first pass may only pull in parts of the maths library lazily; the second pass nothing
    assert all(name.split(".")[0] in ("sympy", "mpmath") for name in report["first"]), report["first"]
    assert report["second"] == []
    assert set(report["outcomes"]) == {"refused"}
    assert sorted(p.name for p in tmp_path.iterdir()) == before


# -- bombs ---------------------------------------------------------------------------------
@pytest.mark.parametrize("case", [pytest.param(case, marks=[pytest.mark.slow] if case in SLOW_BOMBS else [])
                                  for case in BOMBS])
def test_bombs_are_refused_quickly_in_bounded_memory(case: str, parser: str) -> None:
    if parser == "pure Python" and case in ("many nodes", "many nodes in flow style", "quadratic blowup"):
        pytest.skip("PyYAML's own parser reads about 20 000 nodes a second: bounded, but slow")
    text = BOMBS[case]()
    error = assert_refused_safely(text)
    if case in ("many nodes", "many nodes in flow style", "quadratic blowup"):  # floods: the node count
        assert f"at most {yamlsafe.MAX_NODES} YAML nodes" in str(error)


def test_deep_nesting_is_refused_before_parsing(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_parsing(*args: object, **kwargs: object) -> None:
        raise AssertionError("the parser was reached")

    monkeypatch.setattr(yamlsafe.yaml, "parse", no_parsing)
    error = assert_refused_safely("[" * 100_000 + "]" * 100_000)
    assert f"nested at most {yamlsafe.MAX_DEPTH} deep" in str(error)


def test_deep_nesting_is_refused_even_where_the_quick_scan_cannot_see_it() -> None:
    # brackets inside quoted text fool the quick scan; the composer still counts the real depth
    text = "a: " + '["]", ' * 30 + "[" * 50 + "]" * 50 + "]" * 30 + "\n"
    error = assert_refused_safely(text)
    assert "nested at most" in str(error)


def test_the_quick_scan_ignores_brackets_in_quoted_text_and_comments() -> None:
    text = GOOD + "description: '" + "[" * 100 + "'\nnotes: \"" + "{" * 100 + "\"  # " + "[" * 100 + "\n"
    assert len(loads(text)) == 3


def test_a_50_megabyte_file_is_refused_without_reading_it(tmp_path: Path) -> None:
    target = tmp_path / "huge.yaml"
    with target.open("wb") as stream:
        stream.write(GOOD.encode())
        stream.seek(50_000_000)
        stream.write(b"\n")
    tracemalloc.start()
    with pytest.raises(ModelFileError, match=r"at most 2000000 bytes") as caught:
        load(target)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 10 * yamlsafe.MAX_FILE_BYTES
    assert caught.value.path == str(target)
    # refused by its size alone: no more work than for a file one byte too large
    small = tmp_path / "small.yaml"
    small.write_bytes(b"#" * (yamlsafe.MAX_FILE_BYTES + 1))
    calls = []
    for path in (small, target, small):
        with counted() as work, pytest.raises(ModelFileError, match=r"at most 2000000 bytes"):
            load(path)
        calls.append(work.calls)
    assert calls[1] == calls[2], calls  # the first one warms what the refusal uses


def test_a_50_megabyte_text_is_refused() -> None:
    # refused by its length alone: no more work than for a text one character too long
    calls = []
    for size in (yamlsafe.MAX_FILE_BYTES + 1, 50_000_000, yamlsafe.MAX_FILE_BYTES + 1):
        text = GOOD + "notes: " + "x" * (size - len(GOOD) - 8) + "\n"
        with counted() as work, pytest.raises(ModelFileError) as caught:
            loads(text)
        assert "at most 2000000 characters" in str(caught.value)
        calls.append(work.calls)
    assert calls[1] == calls[2], calls  # the first one warms what the refusal uses


def test_an_endless_stream_is_refused_without_reading_it() -> None:
    if not Path("/dev/zero").exists():
        pytest.skip("no /dev/zero")
    tracemalloc.start()
    with pytest.raises(ModelFileError, match="expected a regular model file, found a pipe or device"):
        load("/dev/zero")
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < yamlsafe.MAX_FILE_BYTES // 2  # reading it up to the limit would hold 2 MB


# -- expressions ---------------------------------------------------------------------------
@pytest.mark.parametrize("case", list(EXPRESSIONS))
def test_hostile_expressions_are_refused_at_load_time(case: str, sandbox: Path) -> None:
    before = sorted(p.name for p in sandbox.iterdir())
    error = assert_refused_safely(law(EXPRESSIONS[case]))
    assert "element 'R1' law" in str(error), str(error)
    assert error.line == 3
    assert sorted(p.name for p in sandbox.iterdir()) == before


@pytest.mark.parametrize("field", ["value", "modulus", "parameter", "local parameter"])
def test_every_expression_field_is_checked(field: str) -> None:
    bad = json.dumps("__import__('os')")
    text = {
        "value": GOOD.replace("value: 2.0", f"value: {bad}"),
        "modulus": GOOD.replace("{name: R1, type: R, value: 2.0}", f"{{name: T, type: MTF, modulus: {bad}}}"),
        "parameter": f"parameters: {{k: {bad}}}\n" + GOOD,
        "local parameter": GOOD.replace("value: 2.0", f"value: k, params: {{k: {bad}}}"),
    }[field]
    error = assert_refused_safely(text)
    assert "__import__" in str(error)


def test_messages_quote_long_input_only_in_part() -> None:
    error = assert_refused_safely(GOOD.replace("R1", "R" * 5_000))
    assert len(str(error)) < 2_000


# -- one name defined many times -----------------------------------------------------------------------
@pytest.mark.slow
def test_a_name_defined_many_times_is_checked_in_linear_time() -> None:
    """4500 sources driven by one input (near the node limit): one name defined alike 4500 times, in linear work.

    Linear work is told by the growth of the function calls from 1500 to 4500 definitions (3 times
    the work: about 3 times the calls; a comparison of every pair would make 9 times as many), which
    the load of the machine does not change.
    """

    def text_of(count: int, clashing: bool) -> str:
        lines = ["elements:", "  - {name: J, type: '0'}"]
        lines += [f"  - {{name: V{i}, type: Se, input: u}}" for i in range(count)]
        lines += ["  - {name: R, type: R, law: 'k*f', params: {k: 2.0}}", "bonds:", "  - [J, R]"]
        lines += [f"  - [V{i}, J]" for i in range(count)]
        outputs = ["outputs: [" + ", ".join(["u"] * count) + "]"] if clashing else []
        return "\n".join(lines + outputs) + "\n"

    def calls(text: str, clashing: bool) -> int:
        with counted() as work:
            if clashing:
                match = "output 'u' clashes with input 'u' of element 'V0' \\(line 3\\)"
                with pytest.raises(ModelFileError, match=match):
                    loads(text)
            else:
                assert len(loads(text)) == text.count("type: Se") + 2
        return work.calls

    for clashing in (False, True):
        calls(text_of(10, clashing), clashing)  # warms the caches of the loader
        growth = calls(text_of(4500, clashing), clashing) / calls(text_of(1500, clashing), clashing)
        # linear: 3; a comparison of every pair: 9
        assert growth < 6.0, f"4500 definitions took {growth:.2f} times the calls of 1500"

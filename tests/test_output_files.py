"""Output files: never over an input, never over a device, a FIFO or a folder, and a set all or nothing.

The inputs of a model are its file and every component file it reads
(nested ones too); every output of the command line (``--csv``, ``--plot``,
``--bode``, ``--step``, ``--out``, ``-o`` and the ``.h`` beside a ``.c``)
and of :func:`bondgraph.export` is checked against all of them, through
symbolic links, before anything is written. The expected results are the
files' own bytes before the command, read back afterwards.
"""

from __future__ import annotations

import errno
import os
import stat
import sys
from pathlib import Path

import pytest
from limits import within

import bondgraph
import bondgraph.io.files as files
from bondgraph import BondGraph, BondGraphError, ParameterError, derive_equations, load
from bondgraph.cli import main

SPRING = """\
name: spring
parameters: {k: 50.0}
elements:
  - {name: J, type: "0", domain: translational}
  - {name: C, type: C, value: 1/k}
bonds: [[J, C]]
ports:
  - {name: end, at: J, domain: translational}
"""

CELL = """\
name: cell
components:
  - {name: sp, model: spring.yaml}
elements:
  - {name: J, type: "1", domain: translational}
  - {name: m, type: I, value: 2.0}
bonds: [[J, m], [J, sp.end]]
ports:
  - {name: a, at: J, domain: translational}
"""

TOP = """\
name: top
components:
  - {name: c, model: cell.yaml}
elements:
  - {name: F, type: Se, input: F, domain: translational}
bonds: [[F, c.a]]
outputs: [c.m.f]
"""

POSIX = pytest.mark.skipif(sys.platform.startswith("win"), reason="symbolic links, FIFOs and devices as on POSIX")


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    """A model (top.yaml) made of a component (cell.yaml) that uses another (spring.yaml)."""
    for name, text in {"spring.yaml": SPRING, "cell.yaml": CELL, "top.yaml": TOP}.items():
        (tmp_path / name).write_text(text)
    return tmp_path


def contents(folder: Path) -> dict[str, bytes | str]:
    """Every entry of ``folder``: a file's bytes, or what a link points to, or the kind of node."""
    found: dict[str, bytes | str] = {}
    for entry in sorted(folder.iterdir()):
        if entry.is_symlink():
            found[entry.name] = f"-> {os.readlink(entry)}"
        elif entry.is_file():
            found[entry.name] = entry.read_bytes()
        else:
            found[entry.name] = stat.filemode(entry.lstat().st_mode)[0]  # d, p, c ...
    return found


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


# -- the files a model was read from -------------------------------------------------------------------

def test_a_loaded_model_knows_its_file_and_every_component_file(folder: Path) -> None:
    bg = load(folder / "top.yaml")
    expected = tuple((folder / name).resolve() for name in ("top.yaml", "cell.yaml", "spring.yaml"))
    assert bg.files == expected
    eqs = derive_equations(bg)
    assert bg.snapshot().files == bg.copy().files == eqs.model.files == bg.with_element("F").files == expected
    assert load(folder / "cell.yaml").files == expected[1:]


@POSIX
def test_the_files_are_the_resolved_ones(folder: Path) -> None:
    (folder / "link.yaml").symlink_to("top.yaml")
    assert load(folder / "link.yaml").files[0] == (folder / "top.yaml").resolve()


def test_a_graph_built_in_python_has_the_files_of_its_components_only(folder: Path) -> None:
    bg = BondGraph("built").add("F", "Se", input="F")
    assert bg.files == ()
    bg.add_component("c", load(folder / "cell.yaml"), source="somewhere/else.yaml")
    bg.connect("F", "c.a")
    assert bg.files == ((folder / "cell.yaml").resolve(), (folder / "spring.yaml").resolve())
    library = bondgraph.library.component("dc_motor")
    assert library.files == (bondgraph.library.path("dc_motor").resolve(),)


def test_text_read_with_loads_keeps_only_the_component_files_it_read(folder: Path) -> None:
    bg = bondgraph.loads(TOP, path=str(folder / "top.yaml"))
    assert bg.files == ((folder / "cell.yaml").resolve(), (folder / "spring.yaml").resolve())


def test_a_snapshot_cannot_be_given_more_files(folder: Path) -> None:
    frozen = load(folder / "top.yaml").snapshot()
    with pytest.raises(bondgraph.ModelError, match="frozen snapshot"):
        frozen.note_file(folder / "other.yaml")
    assert len(frozen.files) == 3


# -- no output over an input ----------------------------------------------------------------------------

LINKED = {  # option -> (the link's name, the argv before it)
    "simulate --csv": ("t.csv", ["simulate", "{m}", "--t", "1", "--input", "F=1", "--csv"]),
    "simulate --plot": ("t.png", ["simulate", "{m}", "--t", "1", "--input", "F=1", "--plot"]),
    "analyze --bode": ("b.png", ["analyze", "{m}", "--input", "F", "--output", "c.m.f", "--bode"]),
    "analyze --step": ("s.svg", ["analyze", "{m}", "--input", "F", "--output", "c.m.f", "--step"]),
    "sweep --out": ("w.csv", ["sweep", "{m}", "--param", "c.sp.k=40:50:2", "--t", "1", "--input", "F=1",
                              "--executor", "serial", "--out"]),
    "draw -o png": ("d.png", ["draw", "{m}", "-o"]),
    "draw -o dot": ("d.dot", ["draw", "{m}", "-o"]),
    "export -o": ("e.py", ["export", "{m}", "-o"]),
}


@POSIX
@pytest.mark.parametrize("option", list(LINKED))
@pytest.mark.parametrize("component", ["cell.yaml", "spring.yaml"])
def test_no_output_option_writes_through_a_link_to_a_component_file(
    folder: Path, option: str, component: str, capsys: pytest.CaptureFixture[str]
) -> None:
    name, argv = LINKED[option]
    (folder / name).symlink_to(component)
    before = contents(folder)
    code = main([a.replace("{m}", str(folder / "top.yaml")) for a in argv] + [str(folder / name)])
    line = one_line(capsys.readouterr().err)
    assert code == 2
    assert f"{folder / name}: the output would overwrite the input file {folder.resolve() / component}" in line
    assert contents(folder) == before


@pytest.mark.parametrize("argv", [
    ["simulate", "{m}", "--t", "1", "--input", "F=1", "--csv", "{c}"],
    ["export", "{m}", "--to", "python", "-o", "{c}"],
    ["sweep", "{m}", "--param", "c.sp.k=40:50:2", "--t", "1", "--input", "F=1", "--executor", "serial",
     "--out", "{c}"],
], ids=["simulate", "export", "sweep"])
def test_no_command_writes_over_a_component_file_named_as_it_is(
    folder: Path, argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    spring = folder / "spring.csv"  # a component file may have any suffix: here one an output can have
    (folder / "spring.yaml").rename(spring)
    (folder / "cell.yaml").write_text(CELL.replace("spring.yaml", "./spring.csv"))
    before = contents(folder)
    code = main([a.replace("{m}", str(folder / "top.yaml")).replace("{c}", str(spring)) for a in argv])
    line = one_line(capsys.readouterr().err)
    assert code == 2 and f"{spring}: the output would overwrite the input file" in line
    assert contents(folder) == before


def test_export_writes_over_no_file_the_model_was_read_from(folder: Path) -> None:
    eqs = derive_equations(load(folder / "top.yaml"))
    before = contents(folder)
    for name in ("top.yaml", "cell.yaml", "spring.yaml"):
        with pytest.raises(ParameterError, match=f"{name}: the output would overwrite the input file"):
            bondgraph.export_code(eqs, folder / name, to="python")
    assert contents(folder) == before


def test_a_c_export_never_writes_its_header_over_the_model(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A model file named m.h: ``-o m.c`` writes m.h too."""
    model = tmp_path / "m.h"
    model.write_bytes(bondgraph.library.model_path("rlc_series").read_bytes())
    before = contents(tmp_path)
    assert main(["export", str(model), "-o", str(tmp_path / "m.c")]) == 2
    line = one_line(capsys.readouterr().err)
    assert f"{model}: the output would overwrite the input file" in line and "a .h and a .c" in line
    assert contents(tmp_path) == before


@POSIX
def test_a_c_export_never_writes_through_a_sibling_linked_to_the_model(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    model = tmp_path / "m.yaml"
    model.write_bytes(bondgraph.library.model_path("rlc_series").read_bytes())
    (tmp_path / "out.h").symlink_to("m.yaml")
    before = contents(tmp_path)
    assert main(["export", str(model), "-o", str(tmp_path / "out.c")]) == 2
    assert f"{tmp_path / 'out.h'}: the output would overwrite the input file" in one_line(capsys.readouterr().err)
    assert contents(tmp_path) == before


@POSIX
def test_a_drawing_from_python_never_writes_over_its_model(folder: Path) -> None:
    (folder / "picture.png").symlink_to("top.yaml")
    before = contents(folder)
    with pytest.raises(ParameterError, match=r"picture\.png: the output would overwrite the input file"):
        bondgraph.draw(load(folder / "top.yaml"), path=folder / "picture.png")
    assert contents(folder) == before


@POSIX
def test_the_paper_figures_never_write_over_a_bundled_model(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import bondgraph.tilt

    copy = tmp_path / "tilt_conventional.yaml"  # stands in for the installed file
    copy.write_bytes(bondgraph.library.model_path("tilt_conventional").read_bytes())
    original = bondgraph.library.model_path
    monkeypatch.setattr(bondgraph.library, "model_path",
                        lambda name: copy if name == "tilt_conventional" else original(name))
    figures = tmp_path / "figures"
    figures.mkdir()
    (figures / "fig06_gain_conventional.png").symlink_to(copy)
    with pytest.raises(ParameterError, match=r"fig06_gain_conventional\.png: the output would overwrite the input"):
        bondgraph.tilt.paper_figures(figures)
    assert copy.read_bytes() == original("tilt_conventional").read_bytes()
    assert [p.name for p in figures.iterdir()] == ["fig06_gain_conventional.png"]


# -- two outputs that are one file ----------------------------------------------------------------------

def test_two_outputs_of_one_command_that_are_one_file_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    target = tmp_path / "plot.png"
    assert main(["analyze", "rlc_series", "--input", "u_V", "--output", "C1.e", "--bode", str(target),
                 "--step", str(tmp_path / "." / "plot.png")]) == 2
    assert "are one file" in one_line(capsys.readouterr().err)
    assert list(tmp_path.iterdir()) == []


@POSIX
def test_a_c_export_whose_header_is_a_link_to_its_source_is_refused(tmp_path: Path) -> None:
    (tmp_path / "x.h").symlink_to("x.c")  # a link to a file not written yet
    eqs = derive_equations(bondgraph.load_model("rlc_series"))
    with pytest.raises(ParameterError, match=r"x.c and .*x.h are one file"):
        bondgraph.export_code(eqs, tmp_path / "x.c")
    assert contents(tmp_path) == {"x.h": "-> x.c"}


# -- only regular files, and nothing blocks -----------------------------------------------------------

@POSIX
@pytest.mark.parametrize("linked", [False, True], ids=["fifo", "link-to-fifo"])
def test_a_fifo_is_refused_without_blocking(tmp_path: Path, linked: bool, capsys: pytest.CaptureFixture[str]) -> None:
    os.mkfifo(tmp_path / "pipe")
    target = tmp_path / "out.py"
    if linked:
        target.symlink_to("pipe")
    else:
        (tmp_path / "pipe").rename(target)
    before = contents(tmp_path)
    with within(20):
        code = main(["export", "rlc_series", "-o", str(target)])
    line = one_line(capsys.readouterr().err)
    assert code == 2 and f"{target}: expected a regular file or a new file name, found" in line
    assert "FIFO" in line
    assert contents(tmp_path) == before


@POSIX
def test_a_device_node_is_refused_and_kept(tmp_path: Path) -> None:
    node = tmp_path / "null.py"
    try:
        os.mknod(node, 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # the device of /dev/null, made here
    except (PermissionError, AttributeError):
        pytest.skip("cannot make a device node here")
    eqs = derive_equations(bondgraph.load_model("rlc_series"))
    with pytest.raises(ParameterError, match=r"null\.py: expected a regular file or a new file name, found a char"):
        bondgraph.export_code(eqs, node)
    assert stat.S_ISCHR(node.lstat().st_mode)
    assert [p.name for p in tmp_path.iterdir()] == ["null.py"]


@POSIX
@pytest.mark.skipif(not os.path.exists("/dev/null"), reason="needs /dev/null")
def test_dev_null_behind_a_link_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    link = tmp_path / "null.py"
    link.symlink_to("/dev/null")
    rename = os.replace

    def only_here(source: str | os.PathLike[str], target: str | os.PathLike[str]) -> None:
        # a safety net: whatever happens, this test never replaces the machine's /dev/null
        assert Path(os.path.realpath(target)).is_relative_to(tmp_path.resolve()), f"would replace {target}"
        rename(source, target)

    monkeypatch.setattr(os, "replace", only_here)
    code = main(["export", "rlc_series", "-o", str(link)])
    line = one_line(capsys.readouterr().err)
    assert code == 2 and f"{link}: expected a regular file or a new file name" in line
    assert "a symbolic link to a character device (/dev/null)" in line
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode) and link.is_symlink()


def test_a_folder_in_the_way_of_a_c_export_leaves_the_header_as_it_was(tmp_path: Path) -> None:
    (tmp_path / "m.h").write_bytes(b"/* old header */\n")
    (tmp_path / "m.c").mkdir()
    before = contents(tmp_path)
    eqs = derive_equations(bondgraph.load_model("rlc_series"))
    with pytest.raises(ParameterError, match=r"m\.c: expected a regular file or a new file name, found a directory"):
        bondgraph.export_code(eqs, tmp_path / "m.h")
    assert contents(tmp_path) == before


# -- all or nothing ----------------------------------------------------------------------------------------

def failing_for(suffix: str, monkeypatch: pytest.MonkeyPatch, code: int = errno.EIO) -> None:
    """Make every rename onto a file ending in ``suffix`` fail, as a full or broken disk would."""
    rename = os.replace

    def replace(source: str | os.PathLike[str], target: str | os.PathLike[str]) -> None:
        if os.fspath(target).endswith(suffix):
            raise OSError(code, os.strerror(code), os.fspath(target))
        rename(source, target)

    monkeypatch.setattr(os, "replace", replace)


@pytest.mark.parametrize("existing", [True, False], ids=["replacing", "new"])
def test_a_c_export_whose_source_cannot_be_renamed_leaves_the_header_as_it_was(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, existing: bool
) -> None:
    if existing:
        (tmp_path / "m.h").write_bytes(b"/* old header */\n")
        (tmp_path / "m.c").write_bytes(b"/* old source */\n")
    before = contents(tmp_path)
    eqs = derive_equations(bondgraph.load_model("rlc_series"))
    failing_for(".c", monkeypatch)
    with pytest.raises(BondGraphError, match=r"m\.c: cannot write the file \(Input/output error\)"):
        bondgraph.export_code(eqs, tmp_path / "m.c")
    assert contents(tmp_path) == before  # the header put back (or removed), and no temporary left


def test_a_set_whose_second_file_is_taken_meanwhile_puts_the_first_back(tmp_path: Path) -> None:
    """No patching: the second target becomes a folder while it is written, so its rename fails."""
    first, second = tmp_path / "a.txt", tmp_path / "b.txt"
    first.write_bytes(b"old")
    first.chmod(0o640)

    def taken(path: Path) -> None:
        path.write_bytes(b"new")
        second.mkdir()

    with pytest.raises(BondGraphError, match=r"b\.txt: cannot write the file .*put back"):
        files.write_files({first: b"new", second: taken})
    assert contents(tmp_path) == {"a.txt": b"old", "b.txt": "d"}
    assert first.stat().st_mode & 0o777 == 0o640


def test_a_set_that_cannot_be_put_back_says_where_the_old_contents_are(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    first, second = tmp_path / "a.h", tmp_path / "a.c"
    first.write_bytes(b"old h")
    rename = os.replace

    def replace(source: str | os.PathLike[str], target: str | os.PathLike[str]) -> None:
        if os.fspath(target).endswith(".c") or os.fspath(source).endswith(".old"):
            raise OSError(errno.EIO, os.strerror(errno.EIO), os.fspath(target))
        rename(source, target)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(BondGraphError, match=r"a\.h could not be put back") as caught:
        files.write_files({first: b"new h", second: b"new c"})
    kept = caught.value.message.rsplit("its old contents are in ", 1)[1]
    assert Path(kept).read_bytes() == b"old h" and first.read_bytes() == b"new h"


def test_a_complete_set_leaves_no_temporary_or_copy_and_keeps_permissions(tmp_path: Path) -> None:
    old = tmp_path / "m.h"
    old.write_bytes(b"old")
    old.chmod(0o600)
    written = files.write_files({old: b"h", tmp_path / "m.c": lambda path: path.write_bytes(b"c")})
    assert written == (old, tmp_path / "m.c")
    assert contents(tmp_path) == {"m.c": b"c", "m.h": b"h"} and old.stat().st_mode & 0o777 == 0o600


@POSIX
def test_a_link_to_a_new_file_is_written_through_and_kept(tmp_path: Path) -> None:
    (tmp_path / "out.csv").symlink_to("real.csv")  # dangling until written
    files.write_atomically(tmp_path / "out.csv", b"t\n")
    assert contents(tmp_path) == {"out.csv": "-> real.csv", "real.csv": b"t\n"}


# -- names that are not file names ------------------------------------------------------------------------

@pytest.mark.parametrize("name, reason", [
    ("a\0b.py", r"'a\\x00b.py': expected a file name without NUL characters, found one at character 2"),
    ("x" * 3000 + ".py", r"\(3003 characters\): expected a file name the file system can hold, found one too long "
                         r"for it \(a name of 3003 bytes\)$"),
    ("x" * 3000 + ".c", r"\(3002 characters\): expected a file name the file system can hold, .* \.h and a \.c"),
], ids=["nul", "too-long", "too-long-c"])
def test_a_path_that_is_no_file_name_is_a_bondgraph_error(
    tmp_path: Path, name: str, reason: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    eqs = derive_equations(bondgraph.load_model("rlc_series"))
    with pytest.raises(ParameterError, match=reason):
        bondgraph.export_code(eqs, name)
    assert main(["export", "rlc_series", "-o", name]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith("bondgraph export: ") and "expected a file name" in line and len(line) < 400
    assert list(tmp_path.iterdir()) == []


def test_a_long_name_the_file_system_holds_is_written(tmp_path: Path) -> None:
    """250 characters fit in a name (at most 255 bytes); its temporary file's name must fit too."""
    target = tmp_path / ("y" * 247 + ".py")
    bondgraph.export_code(derive_equations(bondgraph.load_model("rlc_series")), target)
    assert [p.name for p in tmp_path.iterdir()] == [target.name] and target.read_text().startswith('"""')


@pytest.mark.parametrize("path", ["/", ".", "..", "sub/"])
def test_a_folder_name_is_refused_as_an_export_path(
    tmp_path: Path, path: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    eqs = derive_equations(bondgraph.load_model("rlc_series"))
    with pytest.raises(ParameterError, match="expected a file name, found the folder name"):
        bondgraph.export_code(eqs, path, to="python")
    assert list(tmp_path.iterdir()) == []


def test_the_writer_refuses_what_it_cannot_write(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="expected bytes or a function that writes the file, found 'text'"):
        files.write_files({tmp_path / "a.txt": "text"})  # type: ignore[dict-item]
    with pytest.raises(ParameterError, match="expected a mapping of paths to contents"):
        files.write_files([tmp_path / "a.txt"])  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"a\.txt: expected a file in an existing folder, found no folder"):
        files.write_atomically(tmp_path / "missing" / "a.txt", b"")
    assert list(tmp_path.iterdir()) == []

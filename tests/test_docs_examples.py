"""The examples of README.md, docs/user-guide.md and the continuum model pages run here, and
every name docs/api.md lists is importable with the signature the page shows, so the
documentation cannot rot.

How the pages are read (at collection time, so an edited page is tested as it stands):

* A fenced block opens with a line that starts with three backticks and a language
  (``python``, ``bash``, ``toml``) and closes with a line of three backticks.
* Every ``python`` block is one test: it is executed with ``exec`` in a fresh namespace, in a
  fresh temporary working directory (blocks do not share names or files).
* Every ``bash`` block is one test: its lines run in order in one fresh temporary directory,
  so a line may read a file written by an earlier line of the same block.  A line ending in a
  backslash continues on the next; ``#`` starts a comment (``shlex`` rules).

  - ``grainflow ARGS`` runs as ``python -m validation.cli ARGS`` with this interpreter and
    must exit with status 0;
  - ``pip ...``, ``python -m pytest ...`` and ``pytest ...`` lines are skipped (installing,
    and the suite itself); ``A && B`` is the command ``A``, then ``B``;
  - ``python -m validation.benchmarks.NAME ARGS`` lines are tests of their own (below);
  - any other line fails the test: the harness would otherwise skip it unseen.

* Every ``toml`` block whose first line is a comment naming a file (``# case.toml``) is
  written under that name into the working directory of each ``bash`` block of the same
  page before the block runs.  A ``--config FILE`` that no block provides fails the test.
* A ``python -m validation.benchmarks.NAME`` line runs in its own temporary directory and
  must exit 0.  Its test is marked ``slow`` (kept out of CI) unless ``NAME --quick`` is in
  :data:`QUICK_BENCHMARKS`, which records the measured wall time of each quick benchmark.

Every line's wall time is printed (``pytest -s`` shows them).
"""
from __future__ import annotations

import dataclasses
import importlib
import inspect
import os
import re
import shlex
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: the pages whose examples run here (docs/creep.md is not one: its examples run the compact
#: grain-resolved case, half an hour each)
EXAMPLE_PAGES = ("README.md", "docs/user-guide.md", "docs/model.md", "docs/model-behaviour.md",
                 "docs/ngf.md")
API_PAGE = "docs/api.md"
#: seconds a single example line may take before it counts as broken
LINE_TIMEOUT = 900
#: benchmarks whose ``--quick`` run is cheap enough for CI: wall seconds measured on two
#: shared cores (``dem`` needs LAMMPS, the optional ``bench-dem`` extra, so it is not here)
QUICK_BENCHMARKS = {"twophase": 6, "ngf": 6, "coupling": 10, "lbm": 27}
PACKAGES = ("continuum", "discrete", "validation")

_FENCE = re.compile(r"^```[ \t]*(\w*)[^\n]*\n(.*?)^```[ \t]*$", re.M | re.S)
_FILE_COMMENT = re.compile(r"^#\s*([\w.-]+\.toml)\s*$")


# ------------------------------------------------------------------------------------------
# reading the pages
@dataclasses.dataclass(frozen=True)
class Block:
    page: str
    line: int          # line of the opening fence (1-based)
    lang: str
    text: str

    @property
    def id(self) -> str:
        return f"{self.page}:{self.line}"


def blocks(text: str, page: str) -> list[Block]:
    """The fenced blocks of a Markdown text, in order."""
    out = []
    for m in _FENCE.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        out.append(Block(page, line, m.group(1).lower(), m.group(2)))
    return out


def page_blocks(page: str) -> list[Block]:
    path = ROOT / page
    return blocks(path.read_text(encoding="utf-8"), page) if path.exists() else []


def toml_files(page_blocks_: list[Block]) -> dict[str, str]:
    """``{name: content}`` of the toml blocks whose first line names a file."""
    files = {}
    for b in page_blocks_:
        if b.lang == "toml":
            first = b.text.splitlines()[0] if b.text.strip() else ""
            m = _FILE_COMMENT.match(first.strip())
            if m:
                files[m.group(1)] = b.text
    return files


def command_lines(text: str) -> list[str]:
    """The commands of a bash block: continuations joined, blank and comment lines dropped,
    and a line ``A && B`` taken as the command ``A`` then ``B`` (as the shell runs it: ``B``
    only once ``A`` succeeded, so ``pip install . && grainflow transport`` tests the
    transport)."""
    out, cur = [], ""
    for raw in text.splitlines():
        if raw.rstrip().endswith("\\"):
            cur += raw.rstrip()[:-1] + " "
            continue
        cur += raw
        if cur.strip() and not cur.strip().startswith("#"):
            out.append(cur.strip())
        cur = ""
    if cur.strip():
        out.append(cur.strip())
    return [part.strip() for line in out for part in line.split(" && ") if part.strip()]


def classify(line: str) -> tuple[str, list[str]]:
    """``(kind, argv)``: kind is ``grainflow``, ``skip``, ``benchmark`` or ``unknown``."""
    try:
        argv = shlex.split(line, comments=True)
    except ValueError:
        return "unknown", []
    if not argv:
        return "skip", argv
    if argv[0] == "pip" or argv[0] == "pytest" or argv[:3] == ["python", "-m", "pytest"]:
        return "skip", argv
    if argv[0] == "grainflow":
        return ("unknown" if set(argv) & {"&&", "||", "|", ";", ">", "<", "&"} else
                "grainflow"), argv
    if argv[:2] == ["python", "-m"] and len(argv) > 2 \
            and argv[2].startswith("validation.benchmarks."):
        return "benchmark", argv
    return "unknown", argv


# ------------------------------------------------------------------------------------------
# running them
def run_line(argv: list[str], cwd: Path, label: str) -> float:
    """Run one example command in ``cwd``; fail the test unless it exits 0.  Returns the
    wall time."""
    cmd = [sys.executable, "-m", "validation.cli", *argv[1:]] if argv[0] == "grainflow" \
        else [sys.executable, *argv[1:]]
    t0 = time.perf_counter()
    try:
        res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True,
                             timeout=LINE_TIMEOUT, env={**os.environ, "MPLBACKEND": "Agg"})
    except subprocess.TimeoutExpired:
        pytest.fail(f"{label}: `{shlex.join(argv)}` ran past {LINE_TIMEOUT} s")
    wall = time.perf_counter() - t0
    print(f"[{wall:7.1f} s] {shlex.join(argv)}")
    if res.returncode != 0:
        pytest.fail(f"{label}: `{shlex.join(argv)}` exited {res.returncode}\n"
                    f"--- stdout (end)\n{res.stdout[-3000:]}\n--- stderr (end)\n"
                    f"{res.stderr[-3000:]}", pytrace=False)
    return wall


def run_bash_block(block: Block, cwd: Path, files: dict[str, str]) -> list[str]:
    """Every line of ``block`` in ``cwd`` (module docstring); returns the lines run."""
    for name, content in files.items():
        (cwd / name).write_text(content, encoding="utf-8")
    ran = []
    for line in command_lines(block.text):
        kind, argv = classify(line)
        label = f"{block.id}"
        if kind == "unknown":
            pytest.fail(f"{label}: `{line}` is not a line the docs harness runs (grainflow "
                        "commands, pip lines and python -m validation.benchmarks.NAME; see "
                        "tests/test_docs_examples.py)", pytrace=False)
        if kind != "grainflow":
            continue
        if "--config" in argv:
            i = argv.index("--config")
            cfg = argv[i + 1] if i + 1 < len(argv) else ""
            if not (cwd / cfg).exists():
                pytest.fail(f"{label}: `{line}` reads {cfg!r}, which no ```toml block of "
                            f"{block.page} provides (first line `# {cfg}`)", pytrace=False)
        run_line(argv, cwd, label)
        ran.append(line)
    return ran


def run_python_block(block: Block, cwd: Path) -> None:
    code = compile(block.text, f"{block.id} (python block)", "exec")
    old = Path.cwd()
    os.chdir(cwd)
    try:
        t0 = time.perf_counter()
        exec(code, {"__name__": "__docs_example__"})
        print(f"[{time.perf_counter() - t0:7.1f} s] python block {block.id}")
    finally:
        os.chdir(old)


# ------------------------------------------------------------------------------------------
# collection
def _example_params():
    python, bash, bench = [], [], []
    for page in EXAMPLE_PAGES:
        bl = page_blocks(page)
        for b in bl:
            if b.lang in ("python", "py"):
                python.append(pytest.param(b, id=b.id))
            elif b.lang in ("bash", "sh", "shell", "console"):
                bash.append(pytest.param(b, id=b.id))
                for line in command_lines(b.text):
                    kind, argv = classify(line)
                    if kind != "benchmark":
                        continue
                    name = argv[2].rsplit(".", 1)[-1]
                    quick = "--quick" in argv and name in QUICK_BENCHMARKS
                    marks = () if quick else (pytest.mark.slow,)
                    bench.append(pytest.param(argv, id=f"{b.id}:{name}", marks=marks))
    return python, bash, bench


PYTHON_BLOCKS, BASH_BLOCKS, BENCHMARK_LINES = _example_params()


@pytest.mark.parametrize("block", PYTHON_BLOCKS)
def test_python_example_runs(block, tmp_path):
    run_python_block(block, tmp_path)


@pytest.mark.parametrize("block", BASH_BLOCKS)
def test_bash_example_runs(block, tmp_path):
    files = toml_files(page_blocks(block.page))
    ran = run_bash_block(block, tmp_path, files)
    if not ran:
        pytest.skip(f"{block.id}: no grainflow line (install lines only)")


@pytest.mark.parametrize("argv", BENCHMARK_LINES)
def test_benchmark_example_runs(argv, tmp_path):
    if argv[2].endswith(".dem"):
        from validation import lammps
        if not lammps.available():
            pytest.skip("LAMMPS is not installed (extra bench-dem)")
    run_line(argv, tmp_path, "benchmark")


def test_the_pages_have_examples():
    """The harness sees the examples: both pages exist and have runnable blocks, and the
    user guide shows every subcommand."""
    for page in EXAMPLE_PAGES:
        assert (ROOT / page).exists(), page
        bl = page_blocks(page)
        assert any(b.lang == "python" for b in bl), f"{page}: no python block"
        lines = [classify(x) for b in bl if b.lang == "bash" for x in command_lines(b.text)]
        assert any(k == "grainflow" for k, _ in lines), f"{page}: no grainflow line"
    guide = [argv for b in page_blocks("docs/user-guide.md") if b.lang == "bash"
             for k, argv in map(classify, command_lines(b.text)) if k == "grainflow"]
    shown = {argv[1] for argv in guide if len(argv) > 1}
    assert {"transport", "profile", "creep", "validate"} <= shown, shown


# ------------------------------------------------------------------------------------------
# the harness itself fails on broken examples
def test_harness_fails_on_a_broken_command(tmp_path):
    bad = Block("x.md", 1, "bash", "grainflow transport --no-such-option\n")
    with pytest.raises(pytest.fail.Exception, match="exited 2"):
        run_bash_block(bad, tmp_path, {})


def test_harness_fails_on_a_line_it_cannot_run(tmp_path):
    for text in ("cp a b\n", "grainflow profile --tau-star 0.085 > out.txt\n"):
        with pytest.raises(pytest.fail.Exception, match="not a line the docs harness runs"):
            run_bash_block(Block("x.md", 1, "bash", text), tmp_path, {})


def test_harness_needs_the_config_file_the_page_shows(tmp_path):
    block = Block("x.md", 1, "bash", "grainflow transport --config case.toml\n")
    with pytest.raises(pytest.fail.Exception, match="no ```toml block"):
        run_bash_block(block, tmp_path, {})


def test_harness_reads_blocks_lines_and_files(tmp_path):
    text = ("intro\n```toml\n# case.toml\nslope = 0.01\n```\n\n```bash\n"
            "pip install .   # skipped\n# a comment\ngrainflow validate --list \\\n"
            "    --preset tiny   # joined\npython -m validation.benchmarks.ngf --quick\n```\n"
            "```python\nx = 1\n```\n")
    bl = blocks(text, "x.md")
    assert [(b.lang, b.line) for b in bl] == [("toml", 2), ("bash", 7), ("python", 14)]
    assert toml_files(bl) == {"case.toml": "# case.toml\nslope = 0.01\n"}
    lines = command_lines(bl[1].text)
    assert len(lines) == 3 and lines[0] == "pip install .   # skipped"
    assert [classify(x)[0] for x in lines] == ["skip", "grainflow", "benchmark"]
    assert classify(lines[1])[1] == ["grainflow", "validate", "--list", "--preset", "tiny"]
    with pytest.raises(ZeroDivisionError):
        run_python_block(Block("x.md", 1, "python", "1 / 0\n"), tmp_path)


# ------------------------------------------------------------------------------------------
# docs/api.md
_API_NAME = re.compile(r"`((?:%s)(?:\.\w+)+)(?:\((.*?)\))?`" % "|".join(PACKAGES))


def resolve(path: str):
    """The object named by a dotted path: the longest importable module prefix, then
    attributes."""
    parts = path.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ModuleNotFoundError:
            continue
        for attr in parts[i:]:
            obj = getattr(obj, attr)
        return obj
    raise ModuleNotFoundError(path)


def _default(value) -> str:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        try:
            if value == type(value)():
                return f"{type(value).__name__}()"
        except TypeError:
            pass
    return repr(value)


def signature_text(obj) -> str:
    """The parameters of ``obj`` as docs/api.md writes them: no annotations, no ``self``,
    no private parameters, defaults as ``repr`` (a dataclass at its defaults as ``Name()``,
    a dataclass field's factory as ``<factory>``)."""
    sig = inspect.signature(obj)
    parts, star = [], False
    params = [p for p in sig.parameters.values()
              if p.name not in ("self", "cls") and not p.name.startswith("_")]
    for p in params:
        if p.kind is p.KEYWORD_ONLY and not star:
            parts.append("*")
            star = True
        if p.kind is p.VAR_POSITIONAL:
            parts.append(f"*{p.name}")
            star = True
            continue
        if p.kind is p.VAR_KEYWORD:
            parts.append(f"**{p.name}")
            continue
        text = p.name
        if p.default is not p.empty:
            d = p.default
            text += "=" + ("<factory>" if repr(d) == "<factory>" else _default(d))
        parts.append(text)
    if any(p.kind is p.POSITIONAL_ONLY for p in params):
        k = max(i for i, p in enumerate(params) if p.kind is p.POSITIONAL_ONLY)
        parts.insert(k + 1, "/")
    return ", ".join(parts)


def api_entries(text: str) -> list[tuple[str, str | None]]:
    """``(dotted name, shown parameters or None)`` of every backticked ``package.name``
    span of the page."""
    return [(m.group(1), m.group(2)) for m in _API_NAME.finditer(text)]


def test_api_page_names_are_importable_with_their_signatures():
    page = ROOT / API_PAGE
    assert page.exists(), API_PAGE
    entries = api_entries(page.read_text(encoding="utf-8"))
    assert len(entries) > 100, f"{API_PAGE}: only {len(entries)} names found"
    assert {e[0].split(".")[0] for e in entries} == set(PACKAGES)
    missing, wrong = [], []
    for name, shown in entries:
        try:
            obj = resolve(name)
        except (ImportError, AttributeError) as exc:
            missing.append(f"{name}: {exc}")
            continue
        if shown is not None:
            actual = signature_text(obj)
            if shown != actual:
                wrong.append(f"{name}\n    page: ({shown})\n    code: ({actual})")
    assert not missing, f"{API_PAGE} lists names that do not import:\n" + "\n".join(missing)
    assert not wrong, f"{API_PAGE} shows signatures that differ from the code:\n" + \
        "\n".join(wrong)


def test_api_check_sees_a_wrong_name_and_a_wrong_signature():
    entries = api_entries("`continuum.sweep.transport_curve(tau_star)` and "
                          "`continuum.sweep.no_such_function`")
    assert entries == [("continuum.sweep.transport_curve", "tau_star"),
                       ("continuum.sweep.no_such_function", None)]
    assert signature_text(resolve(entries[0][0])) != entries[0][1]
    with pytest.raises(AttributeError):
        resolve(entries[1][0])
    from continuum.parameters import Grains
    assert signature_text(Grains) == "*, diameter=0.005, density=2550.0"

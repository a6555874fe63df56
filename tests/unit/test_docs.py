"""The pages stay true: every Markdown table of README.md and docs/ renders with its header's column count, every
relative link and #anchor resolves, every Python example marked runnable runs, and the docs site builds with
warnings as errors (``mkdocs build --strict``).

A runnable example is a fenced ``python`` block whose preceding line is the comment ``<!-- runnable -->``.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from markdown_it import MarkdownIt

from tests.scripts import benchmark_script

ROOT = Path(__file__).resolve().parents[2]
PAGES = sorted([ROOT / "README.md", *(ROOT / "docs").rglob("*.md")])
RUNNABLE = "<!-- runnable -->"
SEPARATOR_CELL = re.compile(r"^\s*:?-+:?\s*$")
SCHEME = re.compile(r"^[a-z][a-z0-9+.-]*:", re.IGNORECASE)

parser = MarkdownIt("commonmark").enable("table")


def cells(line: str) -> list[str]:
    """The cells of a table row, split on unescaped pipes as GitHub and markdown-it split them."""
    row = line.strip()
    row = row[1:] if row.startswith("|") else row
    row = row[:-1] if row.endswith("|") and not row.endswith("\\|") else row
    return re.split(r"(?<!\\)\|", row)


def table_problems(text: str, name: str = "page") -> list[str]:
    """What is wrong with the tables of Markdown ``text``: a run of lines starting with ``|`` that does not
    render as a table, a separator cell that is not dashes, or a row whose cell count is not the header's."""
    tokens = parser.parse(text)
    lines = text.splitlines()
    rendered = {t.map[0]: t.map[1] for t in tokens if t.type == "table_open" and t.map}
    code = set()
    for t in tokens:
        if t.type in ("fence", "code_block", "html_block") and t.map:
            code.update(range(*t.map))
    problems = []
    start = None
    for i, line in enumerate([*lines, ""]):
        piped = line.lstrip().startswith("|") and i not in code
        if piped and start is None:
            start = i
        if not piped and start is not None:
            if start not in rendered:
                problems.append(f"{name}:{start + 1}: a table that does not render (its separator: "
                                f"{lines[start + 1]!r})" if start + 1 < len(lines)
                                else f"{name}:{start + 1}: a table without a separator")
            else:
                header = cells(lines[start])
                separator = cells(lines[start + 1])
                if not all(SEPARATOR_CELL.match(c) for c in separator) or len(separator) != len(header):
                    problems.append(f"{name}:{start + 2}: separator {lines[start + 1]!r} is not "
                                    f"{len(header)} cells of dashes")
                for j in range(start + 2, i):
                    if len(cells(lines[j])) != len(header):
                        problems.append(f"{name}:{j + 1}: {len(cells(lines[j]))} cells, the header has {len(header)}")
            start = None
    return problems


def slugs(text: str) -> set[str]:
    """The anchors of the headings of Markdown ``text``, as GitHub and as MkDocs (Python-Markdown's toc) make them."""
    tokens = parser.parse(text)
    out = set()
    for k, t in enumerate(tokens):
        if t.type == "heading_open":
            title = "".join(c.content for c in tokens[k + 1].children or [] if c.type in ("text", "code_inline"))
            title = title.strip().lower()
            out.add(re.sub(r"\s", "-", re.sub(r"[^\w\s-]", "", title)))  # GitHub
            out.add(re.sub(r"[-\s]+", "-", re.sub(r"[^\w\s-]", "", title)).strip("-"))  # MkDocs
    return out


def link_problems(page: Path, root: Path = ROOT) -> list[str]:
    """Relative links and images of ``page`` whose file does not exist, or whose #anchor no heading makes."""
    text = page.read_text(encoding="utf-8")
    targets = []
    for t in parser.parse(text):
        for c in t.children or []:
            if c.type == "link_open":
                targets.append(str(c.attrs["href"]))
            elif c.type == "image":
                targets.append(str(c.attrs["src"]))
    problems = []
    for href in targets:
        if SCHEME.match(href) or href.startswith("//"):
            continue
        path, _, anchor = href.partition("#")
        target = (page.parent / path).resolve() if path else page
        if not target.exists():
            problems.append(f"{page.relative_to(root)}: link {href!r}: no such file")
        elif anchor and target.suffix == ".md" and anchor not in slugs(target.read_text(encoding="utf-8")):
            problems.append(f"{page.relative_to(root)}: link {href!r}: no heading makes #{anchor}")
    return problems


def runnable_examples(page: Path) -> list[tuple[int, str]]:
    """The fenced Python examples of ``page`` marked runnable: (line, code)."""
    tokens = parser.parse(page.read_text(encoding="utf-8"))
    return [(t.map[0] + 1 if t.map else 0, t.content) for k, t in enumerate(tokens)
            if t.type == "fence" and t.info.strip() == "python" and k > 0
            and tokens[k - 1].type == "html_block" and tokens[k - 1].content.strip() == RUNNABLE]


EXAMPLES = [(page, line, code) for page in PAGES for line, code in runnable_examples(page)]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_tables_render_with_the_header_column_count(page: Path) -> None:
    assert table_problems(page.read_text(encoding="utf-8"), str(page.relative_to(ROOT))) == []


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_and_anchors_resolve(page: Path) -> None:
    assert link_problems(page) == []


def test_the_readme_has_runnable_examples() -> None:
    assert any(page.name == "README.md" for page, _, _ in EXAMPLES)


@pytest.mark.parametrize(("page", "line", "code"), EXAMPLES,
                         ids=[f"{p.relative_to(ROOT)}:{n}" for p, n, _ in EXAMPLES])
def test_runnable_example_runs(page: Path, line: int, code: str, tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, f"{page.relative_to(ROOT)}:{line}:\n{done.stderr[-3000:]}"


def test_the_checker_fails_a_broken_separator() -> None:
    good = "| a | b |\n|---|---|\n| 1 | 2 |\n"
    assert table_problems(good) == []
    assert table_problems("| a | b |\n|---||---|\n| 1 | 2 |\n")  # the separator leaderboard.py once wrote
    assert table_problems("| a | b |\n|---|-x-|\n| 1 | 2 |\n")
    assert table_problems("| a | b |\n|---|---|\n| 1 | 2 | 3 |\n")  # a row of three cells
    assert table_problems("text\n\n| a | b |\n| 1 | 2 |\n")  # no separator
    assert table_problems("```\n| not | a table |\n```\n") == []  # code is not a table
    assert table_problems("| a | `x\\|y` |\n|---|---|\n| 1 | 2 |\n") == []  # an escaped pipe is no cell edge
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert table_problems(readme) == []
    assert table_problems(readme.replace("\n|---|---|---|\n", "\n|---||---||---|\n", 1))  # the README's first table


def test_the_checker_fails_a_broken_link(tmp_path: Path) -> None:
    (tmp_path / "other.md").write_text("# A heading\n", encoding="utf-8")
    page = tmp_path / "page.md"
    page.write_text("[ok](other.md#a-heading) [bad](missing.md) [bad anchor](other.md#nowhere)\n", encoding="utf-8")
    problems = link_problems(page, tmp_path)
    assert len(problems) == 2 and "missing.md" in problems[0] and "#nowhere" in problems[1]


README = ROOT / "README.md"
README_SECTIONS = ("Install", "Quickstart", "The environment card", "Results at a glance",
                   "Train, evaluate, your own controller", "Documentation", "Citation")


def test_the_readme_is_short_and_has_its_sections() -> None:
    text = README.read_text(encoding="utf-8")
    assert len(text.encode()) <= 12 * 1024
    headings = [line[3:].strip() for line in text.splitlines() if line.startswith("## ")]
    assert headings == list(README_SECTIONS)
    assert "](docs/demo/demo.gif)" in text.split("## Install")[0]  # the GIF, before the install
    for words in ("w_a = 1", "w_s = 1", "w_u = 0.01", "w_c = 1", "about -1 per step", "download.pytorch.org/whl/cpu"):
        assert words in text, words
    extras = set(re.findall(r"^\| `([a-z]+)` \|", text.split("## Install")[1].split("## Quickstart")[0], re.M))
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    declared = set(re.findall(r"^([a-z]+) = \[", pyproject.split("[project.optional-dependencies]")[1].split("\n[")[0],
                              re.M))
    assert extras == declared


def test_the_readme_test_command_is_what_ci_runs() -> None:
    command = ('python3 -m venv .venv && . .venv/bin/activate && pip install ".[test]" && ruff check . && mypy '
               "&& pytest")
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").strip().splitlines()[-1]
    assert ci == command
    assert f"```bash\n{command}\n```" in README.read_text(encoding="utf-8")


def readme_table():
    return benchmark_script("readme_table")


@pytest.mark.slow
def test_the_readme_results_table_is_what_its_command_prints() -> None:
    pytest.importorskip("rliable", reason="the benchmark extra is not installed")
    rt = readme_table()
    assert rt.current(README.read_text(encoding="utf-8")) == rt.table(ROOT / "docs" / "benchmark"), \
        "the README's table is stale: python benchmarks/readme_table.py --write README.md"


def test_the_results_table_replaces_only_the_lines_between_its_markers() -> None:
    rt = readme_table()
    text = f"a\n{rt.BEGIN}\nold\nrows\n{rt.END}\nb\n"
    assert rt.replace(text, "new\n") == f"a\n{rt.BEGIN}\nnew\n{rt.END}\nb\n"
    assert rt.current(rt.replace(text, "new\n")) == "new\n"
    with pytest.raises(ValueError, match="expected one line"):
        rt.replace(f"a\n{rt.END}\n{rt.BEGIN}\n", "new\n")
    with pytest.raises(ValueError, match="expected one line"):
        rt.current("no markers\n")


def modules(package: str, skip: tuple[str, ...] = ()) -> list[str]:
    """The dotted names of the modules and packages under ``package`` (a folder of the repository), less the
    subpackages ``skip`` (and anything under them) and private modules."""
    root = ROOT / package.replace(".", "/")
    names = []
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        if any(p.startswith("_") for p in parts) or any(".".join(parts).startswith(s) for s in skip):
            continue
        names.append(".".join(parts))
    return names


API_PAGES = {  # page of the site -> the modules it documents
    "api/aalc_gym": modules("aalc_gym", skip=("aalc_gym.envs",)),
    "api/envs": modules("aalc_gym.envs"),
    "api/agents": modules("agents", skip=("agents.compare", "agents.policy", "agents.run_folder")),
}


@pytest.mark.skipif(importlib.util.find_spec("mkdocs") is None or importlib.util.find_spec("mkdocstrings") is None,
                    reason="the docs extra (pip install '.[docs]') is not installed")
def test_the_docs_site_builds_with_warnings_as_errors(tmp_path: Path) -> None:
    path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)
    env = {**os.environ, "PYTHONPATH": path, "NO_MKDOCS_2_WARNING": "1"}
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-4000:]
    assert (tmp_path / "site" / "api" / "env" / "index.html").stat().st_size > 10_000
    for page, names in API_PAGES.items():  # every module of the package has its section
        html = (tmp_path / "site" / page / "index.html").read_text(encoding="utf-8")
        assert [n for n in names if f'id="{n}"' not in html] == [], page

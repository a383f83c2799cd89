"""The README's examples run as pasted, in order, in an empty folder.

Every fenced block tagged ``bash``, ``python`` or nothing is run, except a block right after
an HTML comment ``<!-- readme-test: skip (reason) -->`` (the install commands, a live server,
a slow recipe). Shell blocks run in ``bash -euo pipefail`` with ``ftpin`` on the PATH (a shim
for ``python -m ftpin`` from this source tree); each Python block runs in a fresh
interpreter, so it must be complete as pasted. All run in one empty temporary folder, in
order, so a block may read what an earlier one wrote but no two blocks may write the same
file.
"""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from _references import private_references

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
EXAMPLES = ROOT / "examples"

SKIP = re.compile(r"<!--\s*readme-test:\s*skip\s*\((?P<reason>[^)]+)\)\s*-->")
FENCE = re.compile(r"^```(?P<lang>[A-Za-z0-9_+-]*)\s*$")
RUN_LANGS = {"", "bash", "sh", "shell", "python"}
MAX_SKIPPED = 5  # the two install commands, the live viewer, the figure recipe, one spare


@dataclass(frozen=True)
class Block:
    """One fenced code block of the README: its language tag, text, first line number and
    the skip reason of a preceding marker (``None`` when it runs)."""

    lang: str
    text: str
    line: int
    skip: str | None

    @property
    def runs(self) -> bool:
        return self.skip is None and self.lang in RUN_LANGS


def parse_blocks(markdown: str) -> list[Block]:
    """The fenced blocks of ``markdown`` in order (unclosed fences are an error)."""
    blocks: list[Block] = []
    lines = markdown.splitlines()
    k = 0
    prev = ""  # last non-blank line before the current position
    while k < len(lines):
        m = FENCE.match(lines[k])
        if m is None:
            if lines[k].strip():
                prev = lines[k]
            k += 1
            continue
        start = k
        k += 1
        body: list[str] = []
        while k < len(lines) and not lines[k].startswith("```"):
            body.append(lines[k])
            k += 1
        if k == len(lines):
            raise ValueError(f"README.md:{start + 1}: unclosed code fence")
        skip = SKIP.search(prev)
        blocks.append(
            Block(m["lang"].lower(), "\n".join(body) + "\n", start + 1, skip and skip["reason"])
        )
        prev = ""
        k += 1
    return blocks


BLOCKS = parse_blocks(README.read_text(encoding="utf-8"))


def test_parser_on_a_known_document() -> None:
    doc = (
        "text\n<!-- readme-test: skip (a server) -->\n```bash\nserve\n```\n"
        "```python\nprint(1)\n```\n```\nls\n```\n```text\nusage\n```\n"
    )
    got = [(b.lang, b.text, b.skip, b.runs) for b in parse_blocks(doc)]
    assert got == [
        ("bash", "serve\n", "a server", False),
        ("python", "print(1)\n", None, True),
        ("", "ls\n", None, True),
        ("text", "usage\n", None, False),
    ]
    with pytest.raises(ValueError, match="unclosed"):
        parse_blocks("```bash\nls\n")


def test_blocks_are_runnable_kinds_and_few_are_skipped() -> None:
    # every block is run or explicitly skipped with a reason: no ```text loophole
    assert [b.line for b in BLOCKS if b.lang not in RUN_LANGS] == []
    skipped = [b for b in BLOCKS if b.skip is not None]
    assert len(skipped) <= MAX_SKIPPED, [(b.line, b.skip) for b in skipped]
    assert sum(b.runs for b in BLOCKS) >= 8  # a guard against a parser that finds nothing


def test_python_blocks_parse() -> None:
    for b in BLOCKS:
        if b.lang == "python":
            ast.parse(b.text, f"README.md:{b.line}")


HEREDOC = re.compile(r"^cat > (?P<name>[\w.]+) <<'EOF'\n(?P<body>.*?)^EOF$", re.M | re.S)


def test_example_files_in_readme_match_examples_folder() -> None:
    written = {m["name"]: m["body"] for b in BLOCKS if b.runs for m in HEREDOC.finditer(b.text)}
    shipped = {p.name: p.read_text(encoding="utf-8") for p in EXAMPLES.iterdir() if p.is_file()}
    assert set(written) == set(shipped), "README's example files and examples/ differ in names"
    for name, text in shipped.items():
        assert written[name] == text, f"README's {name} differs from examples/{name}"


def _section(markdown: str, title: str) -> str:
    m = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", markdown, re.M | re.S)
    assert m is not None, f"README has no '## {title}' section"
    return m.group(1)


def test_limits_section_names_every_limit() -> None:
    import ftpin.limits as limits

    constants = [
        n
        for n, v in vars(limits).items()
        if re.fullmatch(r"[A-Z][A-Z0-9_]*", n) and isinstance(v, int | float)
    ]
    section = _section(README.read_text(encoding="utf-8"), "Limits")
    missing = [n for n in constants if not re.search(rf"\b{n}\b", section)]
    assert missing == [], "README's Limits section does not name these ftpin.limits constants"


def test_no_private_references() -> None:
    for path in (README, ROOT / "docs" / "theory.md", ROOT / "docs" / "architecture.md"):
        hits = private_references(path)
        assert hits == [], "cite docs/theory.md or the dissertation:\n" + "\n".join(hits)


def test_local_links_exist() -> None:
    text = README.read_text(encoding="utf-8")
    targets = re.findall(r"\]\(((?!https?:)[^)#]+)\)", text)
    assert targets, "no local links found"
    missing = [t for t in targets if not (ROOT / t).exists()]
    assert missing == []


def test_theory_has_the_nine_sections_in_order() -> None:
    text = (ROOT / "docs" / "theory.md").read_text(encoding="utf-8")
    heads = re.findall(r"^## (§\d) (.+)$", text, re.M)
    assert heads == [
        ("§1", "Notation"),
        ("§2", "Kinematic indices"),
        ("§3", "Dynamic indices"),
        ("§4", "Equally fault-tolerant Jacobians"),
        ("§5", "From a Jacobian to a manipulator"),
        ("§6", "Fault-tolerant wrists"),
        ("§7", "Global fault tolerance"),
        ("§8", "Corrections to the dissertation"),
        ("§9", "The physics of a failure"),
    ]


def _snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    return {
        str(p.relative_to(folder)): (p.stat().st_mtime_ns, p.stat().st_size)
        for p in folder.rglob("*")
        if p.is_file()
    }


def _environment(bin_dir: Path) -> dict[str, str]:
    shim = bin_dir / "ftpin"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m ftpin "$@"\n')
    shim.chmod(0o755)
    env = dict(os.environ)
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    env["MPLBACKEND"] = "Agg"
    env.pop("DISPLAY", None)  # nothing may try to open a browser or a window
    return env


def test_readme_examples_run_in_order_in_an_empty_folder(tmp_path: Path) -> None:
    work = tmp_path / "work"
    work.mkdir()
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    env = _environment(bin_dir)
    owner: dict[str, int] = {}  # file -> README line of the block that wrote it
    for b in BLOCKS:
        if not b.runs:
            continue
        before = _snapshot(work)
        if b.lang == "python":
            cmd, stdin = [sys.executable, "-"], b.text
        else:
            cmd, stdin = ["bash", "-euo", "pipefail", "-c", b.text], None
        r = subprocess.run(
            cmd,
            input=stdin,
            cwd=work,
            env=env,
            capture_output=True,
            text=True,
            timeout=180,
            check=False,
        )
        assert r.returncode == 0, (
            f"README.md:{b.line} ({b.lang or 'plain'}) exited {r.returncode}:\n{b.text}\n"
            f"--- stdout (tail)\n{r.stdout[-2000:]}\n--- stderr (tail)\n{r.stderr[-3000:]}"
        )
        after = _snapshot(work)
        for name, stamp in after.items():
            if before.get(name) != stamp:
                assert name not in owner, (
                    f"README.md:{b.line} writes {name}, already written by the block at "
                    f"README.md:{owner[name]}"
                )
                owner[name] = b.line
    assert owner, "the README's examples wrote no files"


def test_ci_runs_the_readme_test_command_verbatim() -> None:
    quick = _section(README.read_text(encoding="utf-8"), "Quick start")
    commands = [b.text.strip() for b in parse_blocks(quick)]
    assert len(commands) == 2 and all(b.skip for b in parse_blocks(quick))
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert commands[1] in ci, ".ci/run must run the README's second quick-start command as is"

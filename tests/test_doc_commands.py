"""Every shell block of README.md and docs/ holds commands that work as written (issue 40's
docs that run; the Python blocks run in test_doc_snippets): each ``holegrasp`` line is parsed
by the command's own parser (its options, values and choices), a synopsis names only options
its command has, each ``make`` target exists, and the quick commands run for real."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = ["README.md", "results/README.md",
         *sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "docs").rglob("*.md")
                 if "_build" not in p.parts)]
BLOCK = re.compile(r"^```(bash|sh|shell|console)\n(.*?)^```", re.DOTALL | re.MULTILINE)
#: Upper-case words and brackets mark a synopsis (a form to fill in), not a command to run.
PLACEHOLDER = re.compile(r"\[|\b[A-Z][A-Z0-9_.]{1,}\b")
#: Commands quick enough to run here as written (seconds each).
RUN_AS_WRITTEN = ("holegrasp loops cup --noise 0.003 --json out/loops.json --html out/loops.html",)


def commands(page: str) -> list[str]:
    """The page's shell commands, a synopsis's continuation lines joined to its first."""
    out: list[str] = []
    for _, block in BLOCK.findall((ROOT / page).read_text()):
        for line in block.splitlines():
            if line.startswith((" ", "\t")) and out and not line.strip().startswith("#"):
                out[-1] += " " + line.strip()
            elif line.strip() and not line.strip().startswith("#"):
                out.append(line.strip())
    return out


ALL = [(page, line) for page in PAGES for line in commands(page)]


def _subparser(tokens: list[str]):
    """The parser of the command (and experiment) a line names."""
    from drake_holegrasp.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices[tokens[1]]
    return sub


def test_the_pages_have_shell_blocks_and_every_line_is_a_command_we_know():
    assert len(ALL) >= 15
    for page, line in ALL:
        assert line.split()[0] in ("holegrasp", "make"), f"{page}: {line}"


@pytest.mark.parametrize("page,line", [x for x in ALL if x[1].startswith("make ")])
def test_every_make_target_exists(page, line):
    target = shlex.split(line, comments=True)[1]
    assert re.search(rf"^{re.escape(target)}:", (ROOT / "Makefile").read_text(), re.M), \
        f"{page}: make {target} is not a target of the Makefile"


@pytest.mark.parametrize("page,line", [x for x in ALL if x[1].startswith("holegrasp ")
                                       and not PLACEHOLDER.search(x[1].split("#")[0])])
def test_every_command_parses_as_written(page, line, tmp_path, monkeypatch, capsys):
    from drake_holegrasp.cli import build_parser

    monkeypatch.chdir(tmp_path)  # the output folders the parser checks are made here
    tokens = shlex.split(line, comments=True)
    try:
        args = build_parser().parse_args(tokens[1:])
    except SystemExit:
        pytest.fail(f"{page}: `{line}` does not parse: {capsys.readouterr().err.strip()}")
    assert args.command == tokens[1]


@pytest.mark.parametrize("page,line", [x for x in ALL if x[1].startswith("holegrasp ")
                                       and PLACEHOLDER.search(x[1].split("#")[0])])
def test_every_synopsis_names_only_options_its_command_has(page, line):
    tokens = shlex.split(line.replace("[", " ").replace("]", " ").replace("|", " "),
                         comments=True)
    known = set(_subparser(tokens)._option_string_actions)
    named = {t.split("=")[0] for t in tokens if t.startswith("--")}
    assert named <= known, f"{page}: `{line}` names {sorted(named - known)}"


@pytest.mark.parametrize("line", RUN_AS_WRITTEN)
def test_the_quick_commands_run_as_written(line, tmp_path, monkeypatch):
    from drake_holegrasp.cli import main

    assert any(line == written for _, written in ALL), f"not in the docs any more: {line}"
    monkeypatch.chdir(tmp_path)
    assert main(shlex.split(line)[1:]) == 0
    for token in shlex.split(line):
        if token.startswith("out/"):
            assert (tmp_path / token).stat().st_size > 0, token

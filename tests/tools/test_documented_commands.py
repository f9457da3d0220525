"""Every vsim command line the README and the docs show names a sub-command that exists
and only options that sub-command's --help lists (a documented option that was renamed
or dropped fails here, not in a user's terminal). Lines are taken from `code spans` that
start with `vsim ` and from code-block lines that do; `vsim X` placeholders and
argument words are not checked, only the -o / --option words."""
import contextlib
import io
import re
from pathlib import Path

import pytest

from vehicle_sim.tools import cli

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", ROOT / "bags" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
OPTION = re.compile(r"(?<![\w-])(--?[a-z][a-z0-9-]*)")


def _command_lines():
    out = []
    for path in DOCS:
        for n, line in enumerate(path.read_text().splitlines(), 1):
            out += [(path, n, m.group(1)) for m in re.finditer(r"`(vsim [^`]+)`", line)]
            s = line.strip()
            if s.startswith("vsim ") and "`" not in s:
                out.append((path, n, re.split(r"\s+#", s)[0]))
    # `vsim X` (a placeholder) and `vsim ...` are not command lines
    return [c for c in out if re.fullmatch(r"vsim [a-z]+(\s.*)?", c[2])]


_HELP = {}


def _help(words):
    if words not in _HELP:
        out = io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
            try:
                rc = cli.main([*words, "--help"])
            except SystemExit as e:
                rc = e.code
        _HELP[words] = (rc in (0, None), out.getvalue())
    return _HELP[words]


LINES = _command_lines()


def test_the_docs_show_many_command_lines():
    assert len(LINES) > 50 and sum(len(OPTION.findall(" ".join(c.split()[2:]))) for *_, c in LINES) > 40


@pytest.mark.parametrize("path, line, command", LINES, ids=[f"{p.name}:{n}" for p, n, _ in LINES])
def test_a_documented_command_line_uses_only_options_its_sub_command_has(path, line, command):
    words = command.split()
    ok, text = _help((words[1],))
    assert ok and text, f"{path.name}:{line}: `vsim {words[1]}` has no --help (no such sub-command?)"
    scope = (words[1],)
    if len(words) > 2 and re.fullmatch(r"[a-z_]+", words[2]):
        ok2, sub = _help((words[1], words[2]))
        if ok2 and sub and sub != text:          # a nested sub-command (bag info, sweep plot, ...)
            scope, text = (words[1], words[2]), sub
    for w in words[2:]:
        for opt in OPTION.findall(w):
            assert re.search(rf"(?<![\w-]){re.escape(opt)}(?![\w-])", text), (
                f"{path.name}:{line}: `{command}`: {opt} is not an option of vsim {' '.join(scope)}")

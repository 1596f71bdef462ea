"""The size limits of the source tree: no file in src/ over 400 lines, no function over 80.

The reference is the tree itself, read with :mod:`ast` (a function's length is
``end_lineno - lineno + 1``: from its ``def`` line to its last line, decorators
not counted; a file's is its number of lines). The known offenders that other
work owns are listed in ``ALLOWED`` explicitly; the test fails if a new one
appears **and** if a listed one has been fixed but is still listed, so the
list can only shrink.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 80

# Known offenders, owned by other helpers of session 5 (issue 20 item 6); the coordinator
# empties this list after merging their work. Keys: a file as its path under src/, a
# function as "path::qualified.name".
ALLOWED: set[str] = set()   # emptied in session 5: every offender fixed


def _functions(tree: ast.AST, prefix: str = ""):
    """(qualified name, node) of every function, methods and nested functions included."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            name = f"{prefix}{node.name}"
            if not isinstance(node, ast.ClassDef):
                yield name, node
            yield from _functions(node, name + ".")
        else:
            yield from _functions(node, prefix)


def offenders(text: str, rel: str) -> dict[str, int]:
    """The over-long file and functions of one source text, as {key: lines}."""
    found = {}
    n = len(text.splitlines())
    if n > MAX_FILE_LINES:
        found[rel] = n
    for name, node in _functions(ast.parse(text)):
        length = node.end_lineno - node.lineno + 1
        if length > MAX_FUNCTION_LINES:
            found[f"{rel}::{name}"] = length
    return found


def _tree_offenders() -> dict[str, int]:
    found = {}
    for path in sorted(SRC.rglob("*.py")):
        found.update(offenders(path.read_text(encoding="utf-8"), path.relative_to(SRC).as_posix()))
    return found


def test_no_new_file_or_function_over_the_limits():
    new = {k: v for k, v in _tree_offenders().items() if k not in ALLOWED}
    assert not new, (f"over {MAX_FILE_LINES} lines per file / {MAX_FUNCTION_LINES} per function "
                     f"(cut by role): {new}")


def test_the_allow_list_holds_only_current_offenders():
    fixed = ALLOWED - set(_tree_offenders())
    assert not fixed, f"fixed, now remove from ALLOWED in {Path(__file__).name}: {sorted(fixed)}"


@pytest.mark.parametrize("body_lines, flagged", [(MAX_FUNCTION_LINES - 1, False),
                                                 (MAX_FUNCTION_LINES, True)])
def test_the_checker_flags_a_function_one_line_over(body_lines, flagged):
    # the reference: a function of def line + body_lines lines is exactly body_lines + 1 long,
    # nested in a class so the qualified name is checked too
    body = "".join(f"        x{i} = {i}\n" for i in range(body_lines))
    text = "class C:\n    @staticmethod\n    def f():\n" + body + "\n\ny = 1\n"
    assert ("m.py::C.f" in offenders(text, "m.py")) is flagged


def test_the_checker_flags_a_file_one_line_over():
    assert offenders("x = 1\n" * MAX_FILE_LINES, "m.py") == {}
    assert offenders("x = 1\n" * (MAX_FILE_LINES + 1), "m.py") == {"m.py": MAX_FILE_LINES + 1}

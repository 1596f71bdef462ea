"""The ``ringbuckle`` command line.

Sub-commands are registered by the modules of this package (``simulate``, ``theory``),
each exposing ``register(subparsers)``; the handler returns an exit status.
Bad input raises :class:`UsageError` (or argparse fails): one line on stderr,
exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import math
import re
import sys

from .. import __version__


class UsageError(Exception):
    """Bad input from the user: reported as one line, exit status 2."""


#: what argparse should read as a (negative) number, not an option: ``-1e-3``, ``-inf``, ``-nan``
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        # argparse's own pattern misses exponents and inf, so "--dt -1e-3" would read "-1e-3"
        # as an option ("expected one argument"); with this, it is a value (rejected if bad)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message):  # one line, no usage dump
        self.exit(2, f"{self.prog}: error: {message}\n")


def finite_float(text: str) -> float:
    """argparse type: a finite float."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite: {text!r}")
    return value


SUBCOMMAND_MODULES = ("simulate", "theory", "compare", "animate", "plot")
#: each sub-command and the module that registers it (``theory`` registers ``units`` too)
COMMANDS = {**{name: name for name in SUBCOMMAND_MODULES}, "units": "theory"}


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``ringbuckle`` parser: every sub-command, or only the sub-command ``only``.

    A sub-command's module imports what its flags need (``simulate``: the solver and numba,
    ``animate``: matplotlib), so ``main`` builds only the one that was asked for: ``ringbuckle
    theory`` starts without importing the solver (benchmarks/cli_start.py measures it).
    """
    parser = _Parser(prog="ringbuckle", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"ringbuckle {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in SUBCOMMAND_MODULES if only is None else (only,):
        importlib.import_module(f"ringbuckle.cli.{name}").register(sub)
    return parser


def _command(argv: list[str]) -> str | None:
    """The module of the sub-command ``argv`` names (its first word); None for help and typos."""
    return COMMANDS.get(argv[0]) if argv else None


def main(argv=None) -> int:
    if argv is None:                 # the command itself (not a call from Python): pin libm too
        from .. import _platform
        _platform.reexec_if_needed()
    words = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(_command(words))
    args = parser.parse_args(words)
    try:
        return int(args.handler(args) or 0)
    except UsageError as exc:
        print(f"ringbuckle {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (OSError, MemoryError) as exc:   # full disk, lost directory, ...: one line, status 1
        from ..io import OutputError
        text = str(exc) if isinstance(exc, OutputError) else f"{exc.__class__.__name__}: {exc}"
        print(f"ringbuckle {args.command}: error: {text}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("ringbuckle: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

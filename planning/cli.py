"""Command-line helpers shared by the scripts: one-line errors and exit code 2.

Bad input (a ``ValueError``, which every error of ours is, or a bad flag) exits 2
with a single line on stderr; nothing else is caught, so real bugs still show a
traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable, NoReturn, Sequence


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse.ArgumentParser`` whose errors are one line on stderr, exit code 2."""

    def error(self, message: str) -> NoReturn:
        fail(f"{self.prog}: {message}")


def positive_int(text: str) -> int:
    """An argparse type: a whole number >= 1 (a bad one is a one-line error, exit 2)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def output_file(text: str, flag: str, formats: Sequence[str]) -> Path:
    """Check an output file name before any work: a known format and a writable place.

    Missing folders are fine (they are created); a name that is a folder, a
    parent that is a file, or an unknown suffix raise a ``ValueError`` naming ``flag``.
    """
    path = Path(text)
    if path.is_dir():
        raise ValueError(f"{flag}: {text} is a folder, not a file")
    suffix = path.suffix.lstrip(".").lower()
    if suffix not in formats:
        raise ValueError(f"{flag}: {text!r} must end in " + ", ".join(f".{f}" for f in formats))
    parent = path.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"{flag}: {parent} is a file, not a folder")
    return path


def fail(message: str) -> NoReturn:
    """Print one line to stderr and exit 2."""
    line = " ".join(str(message).split())
    print(f"error: {line}", file=sys.stderr)
    raise SystemExit(2)


def run_main(main: Callable[[Sequence[str] | None], int | None], argv=None) -> NoReturn:
    """Run ``main(argv)``; a ValueError becomes a one-line error and exit code 2."""
    try:
        code = main(argv)
    except ValueError as e:
        fail(str(e))
    raise SystemExit(code or 0)

"""Atomic file output: write to a temporary file in the same folder, then rename.

A crash part-way never leaves half a file behind: readers see the old file or
the complete new one.
"""

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable


def read_text(path: str | os.PathLike, what: str, error: type[ValueError]) -> str:
    """Read a UTF-8 file; a missing or unreadable file raises ``error`` naming ``what``."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{what} not found: {path}") from None
    except OSError as e:
        raise error(f"{what} {path}: cannot be read ({e.strerror})") from None
    except UnicodeDecodeError as e:
        raise error(f"{what} {path}: not UTF-8 text (bad byte at offset {e.start})") from None


def atomic_write(path: str | os.PathLike, write: Callable[[str], None]) -> Path:
    """Call ``write(tmp_path)`` to produce the file, then rename it onto ``path``.

    Args:
        path: the final file name; its folder is created when missing.
        write: a function that writes the whole file at the given temporary path.

    Returns:
        The final path.
    """
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{final.name}.", suffix=".tmp", dir=final.parent)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, final)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return final


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""

    def write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)

    return atomic_write(path, write)


def atomic_write_json(path: str | os.PathLike, data: Any) -> Path:
    """Write ``data`` as indented JSON to ``path`` atomically."""
    return atomic_write_text(path, json.dumps(data, indent=2, sort_keys=False) + "\n")

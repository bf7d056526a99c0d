"""File input and atomic file output.

Output goes to a temporary file in the same folder, then is renamed: a crash
part-way never leaves half a file behind (readers see the old file or the
complete new one). The file gets the mode the umask gives a new file (0644
under umask 022), not the 0600 of a temporary file.

Input: :func:`load_yaml` reads YAML with the YAML 1.2 float syntax (``1e-3``,
``1e9``, ``.5``), which PyYAML's YAML 1.1 resolver reads as strings, while
Drake's ``yaml_load_typed`` accepts them.
"""

import json
import os
import re
import tempfile
from pathlib import Path
from typing import Any, Callable

import yaml


class Yaml12Loader(yaml.SafeLoader):
    """A SafeLoader whose plain scalars follow the YAML 1.2 core schema for floats."""


Yaml12Loader.yaml_implicit_resolvers = {
    key: [(tag, regexp) for tag, regexp in resolvers if tag != "tag:yaml.org,2002:float"]
    for key, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)
                |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def load_yaml(text: str) -> Any:
    """Parse YAML text (safe types only), reading every YAML 1.2 float as a float.

    Whole numbers (``3``) stay ints; ``1e-3``, ``1E9``, ``-.5``, ``.inf`` are floats.

    Raises:
        yaml.YAMLError: for text that is not YAML.
    """
    return yaml.load(text, Loader=Yaml12Loader)


def read_text(path: str | os.PathLike, what: str, error: type[ValueError]) -> str:
    """Read a UTF-8 file; a missing or unreadable file raises ``error`` naming ``what``."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{what} not found: {path}") from None
    except IsADirectoryError:
        raise error(f"{what} {path}: is a folder, not a file") from None
    except UnicodeDecodeError as e:
        raise error(f"{what} {path}: not UTF-8 text (bad byte at offset {e.start})") from None
    except OSError as e:
        raise error(f"{what} {path}: cannot be read ({e.strerror})") from None


def _umask() -> int:
    """The process's umask (read by setting it and setting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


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
    try:  # from here on: a signal landing in the close or the chmod leaves no temp file
        os.close(fd)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the mode of a new file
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

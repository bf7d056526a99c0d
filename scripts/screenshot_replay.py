"""Screenshot a replay.html in headless Chromium (the README's picture).

    python scripts/screenshot_replay.py REPLAY.html --out PNG [--time SECONDS] [--size WxH]

Opens the page from disk, waits for its Meshcat scene, pauses the recording at
--time (default: its last frame) and writes the PNG atomically. Prints the
page's JavaScript errors, if any, and exits 1 when there were some. Needs
Debian's chromium (apt-get install chromium).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from planning.cli import ArgumentParser, run_main


def size(text: str) -> tuple[int, int]:
    """An argparse type: WIDTHxHEIGHT in pixels."""
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, got {text!r}") from None
    if width < 16 or height < 16:
        raise argparse.ArgumentTypeError(f"must be at least 16x16, got {text!r}")
    return width, height


def main(argv=None) -> int:
    parser = ArgumentParser(prog="screenshot_replay.py", description=__doc__)
    parser.add_argument("replay", help="a replay.html")
    parser.add_argument("--out", required=True, help="the PNG to write")
    parser.add_argument("--time", type=float, help="recording time to show [s]; default the end")
    parser.add_argument("--size", type=size, default=(1024, 768), help="viewport, WIDTHxHEIGHT")
    args = parser.parse_args(argv)
    if not Path(args.replay).is_file():
        raise ValueError(f"replay not found: {args.replay}")

    from diagrams.headless_chromium import BrowserError, capture_replay
    from planning.io import atomic_write

    try:
        capture = capture_replay(args.replay, args.time, *args.size)
    except BrowserError as e:
        raise ValueError(str(e)) from None
    atomic_write(args.out, lambda tmp: Path(tmp).write_bytes(capture.png))
    for error in capture.errors:
        print(f"page error: {error}", file=sys.stderr)
    print(f"wrote {args.out}")
    return 1 if capture.errors else 0


if __name__ == "__main__":
    run_main(main)

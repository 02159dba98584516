"""The progress bars of ``gearmon analyze`` and ``gearmon ingest`` on stderr.

:class:`FileProgress` walks the input files and draws one line of progress as they are read,
only on a terminal and only when it is worth it (several files, or one over
:data:`PROGRESS_BYTES`); :class:`ClusterProgress` is the same bar fed by a distributed ingest as its
logs come back in any order.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

#: Above this size (or with several files) ``analyze`` shows its progress on a terminal. [bytes]
PROGRESS_BYTES = 20 * 2**20


class FileProgress:
    """A one-line progress bar over files on stderr, shown only on a terminal and when worth it."""

    def __init__(self, args: argparse.Namespace, paths: Sequence[str]) -> None:
        import os

        self.paths = list(paths)
        self.sizes = [os.path.getsize(p) if os.path.isfile(p) else 0 for p in self.paths]
        self.show = (
            not getattr(args, "quiet", False)
            and sys.stderr.isatty()
            and (len(self.paths) > 1 or max(self.sizes, default=0) > PROGRESS_BYTES)
        )
        self.total = sum(self.sizes) or 1
        self.done = 0
        self.index = 0

    def __iter__(self) -> Any:
        for index, (path, size) in enumerate(zip(self.paths, self.sizes, strict=True), 1):
            self.index = index
            self(f"reading {size / 2**20:.1f} MB")
            yield path
            self.done += size
            self.clear()
        if self.show:
            print(file=sys.stderr)

    def __call__(self, text: str) -> None:
        import os

        if self.show:
            bar = "#" * int(20 * self.done / self.total)
            name = os.path.basename(self.paths[self.index - 1])
            print(f"\r[{bar:<20}] {self.index}/{len(self.paths)} {name}: {text:<40}", end="", file=sys.stderr, flush=True)

    def clear(self) -> None:
        """Erase the bar before a line of output."""
        if self.show:
            print("\r" + " " * 90 + "\r", end="", file=sys.stderr)


class ClusterProgress(FileProgress):
    """The progress bar of a distributed ingest, fed by the futures as they complete (any order)."""

    count = 0

    def analysed(self, index: int, count: int) -> None:
        """The log at ``index`` of the input is back (or settled on the client); ``count`` so far. [-]"""
        import os

        self.done += self.sizes[index]
        self.count = count
        if self.show:
            bar = "#" * int(20 * self.done / self.total)
            name = os.path.basename(self.paths[index])
            text = f"{name}: analysed"
            print(f"\r[{bar:<20}] {count}/{len(self.paths)} {text:<50}", end="", file=sys.stderr, flush=True)

    def finish(self) -> None:
        """End the bar's line."""
        if self.show:
            print(file=sys.stderr)

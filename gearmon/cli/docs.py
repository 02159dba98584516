"""``gearmon docs``: where the documentation of this gearmon is, or the path of one page."""

from __future__ import annotations

import argparse
from pathlib import Path

from gearmon import __version__
from gearmon.core.errors import GearmonError


def _cmd_docs(args: argparse.Namespace) -> int:
    """``gearmon docs [TOPIC]``: the documentation folder, or one page's path."""
    import gearmon

    root = Path(gearmon.__file__).resolve().parents[1]  # the source tree holding gearmon/ and docs/
    folder = root / "docs"
    if not folder.is_dir():
        raise GearmonError(
            f"the documentation is not installed with gearmon {__version__}: it is README.md and docs/ of the source "
            "distribution; every command's --help describes it"
        )
    pages = sorted(p.stem for p in folder.glob("*.md"))
    if args.topic is None:
        print(f"{root / 'README.md'}")
        print(f"{folder}: {', '.join(pages)}")
        return 0
    if args.topic not in pages:
        raise GearmonError(f"no documentation page {args.topic!r}; pages: {', '.join(pages)}")
    print(folder / f"{args.topic}.md")
    return 0


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``docs`` to the sub-commands ``sub``."""
    doc = sub.add_parser(
        "docs",
        help="where gearmon's documentation is, or the path of one page",
        description="Prints the folder of the documentation (README.md and docs/*.md of the source tree this gearmon "
        "runs from), or with TOPIC the path of docs/TOPIC.md. An installed wheel does not carry it: then the error "
        "says so and where to find it.",
    )
    doc.add_argument("topic", nargs="?", metavar="TOPIC", help="a page: fleet, report, analyze, simulate, ...")
    doc.set_defaults(func=_cmd_docs)

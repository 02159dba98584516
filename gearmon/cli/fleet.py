"""The fleet commands on a stored history: ``status``, ``history``, ``ack``, ``service``, ``remove``, ``restore``, ``db copy``.

Each builds its sub-parser beside its handler; the handlers open the fleet store
(:mod:`gearmon.fleet.store`, imported when a command runs), call one of its methods and print the
result as text (:mod:`gearmon.cli.format`) or JSON. ``gearmon ingest`` has its own module.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from gearmon.cli.format import fmt, status_text, utc_minutes
from gearmon.cli.options import db_parent, positive_float, tail_option, utc_option


def _cmd_status(args: argparse.Namespace) -> int:
    """``gearmon status [TAIL]``: the fleet table worst first, or one airframe's struts."""
    from gearmon.fleet.store import open_store

    with open_store(args.db, create=False) as store:
        if args.tail:
            st = store.status(args.tail)
            print(json.dumps(st.to_dict(), indent=2) if args.json else status_text(st))
            return 0
        fleet = store.fleet()
        if args.json:
            print(json.dumps({"database": str(store.path), "airframes": [a.to_dict() for a in fleet]}, indent=2))
            return 0
        print(f"{'tail':<10} {'type':<8} {'status':<8} {'landings':>8} {'last landing (UTC)':>18}  worst strut / action")
        for a in fleet:
            actions = a.actions()
            print(
                f"{a.tail:<10} {a.aircraft:<8} {a.status:<8} {a.landings:>8} {utc_minutes(a.last_utc):>18}  "
                f"{actions[0] if actions else 'no action'}"
            )
        if not fleet:
            print(f"no airframes in {store.path} yet")
    return 0


def _cmd_history(args: argparse.Namespace) -> int:
    """``gearmon history TAIL``: every stored landing with measured and tracked health per strut."""
    from gearmon.fleet.store import open_store

    with open_store(args.db, create=False) as store:
        doc = store.history(args.tail, args.strut)
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    names = [args.strut] if args.strut else doc["struts"]
    jumps = any(s.get("jump") for landing in doc["landings"] for s in landing["struts"].values())
    print(
        f"{doc['tail']} ({doc['aircraft']}): {len(doc['landings'])} landing(s); health measured / tracked +- 1 sigma"
        + (" (! a jump: the innovation check restarted the track there)" if jumps else "")
    )
    head = f"{'#':>4} {'time (UTC)':<16} {'sink':>5} {'load':>5} {'hard':<4}"
    print(head + "".join(f" {n:>24}" for n in names))
    print(f"{'':>4} {'':<16} {'[m/s]':>5} {'[g]':>5} {'':<4}" + "".join(f" {'meas   tracked':>24}" for _ in names))
    for _, kind, row in _history_rows(doc):
        if kind == "landing":
            print(_landing_line(row, names))
        elif kind == "maintenance":
            note = f" ({row['note']})" if row["note"] else ""
            print(
                f"{'':>4} {utc_minutes(row['order_utc']):<16} {row['strut']} {row['kind']}d, "
                f"health set to {row['health']:g}{note}"
            )
        else:
            back = f", restored {row['restored_utc'][:16].replace('T', ' ')}" if row.get("restored_utc") else ""
            note = f" ({row['note']})" if row["note"] else ""
            print(
                f"{'':>4} {row['utc'][:16].replace('T', ' '):<16} removed {row['path']} "
                f"({row['landings']} landing(s){back}){note}"
            )
    return 0


def _history_rows(doc: dict[str, Any]) -> list[tuple[float, str, dict[str, Any]]]:
    """Landings, maintenance actions and removals in the order they fall: (UNIX time [s], kind, row)."""
    import datetime as dt

    rows = [(float(x["order_utc"]), "landing", x) for x in doc["landings"]]
    rows += [(float(m["order_utc"]), "maintenance", m) for m in doc.get("maintenance", [])]
    rows += [(dt.datetime.fromisoformat(r["utc"]).timestamp(), "removal", r) for r in doc.get("removals", [])]
    order = {"maintenance": 0, "landing": 1, "removal": 2}  # a service at a landing's time comes before it
    number = 0
    out = []
    for when, kind, row in sorted(rows, key=lambda r: (r[0], order[r[1]])):
        if kind == "landing":
            number += 1
            row = row | {"number": number}
        out.append((when, kind, row))
    return out


def _landing_line(landing: dict[str, Any], names: list[str]) -> str:
    """One landing of ``gearmon history``: its number, time, sink rate, load factor, hard flag, each strut's health."""
    cells = []
    for n in names:
        s = landing["struts"].get(n)
        if s is None:
            cells.append(f" {'':>24}")
            continue
        tracked = f"{fmt(s['tracked_health'], '.3f'):>7} +- {fmt(s['tracked_health_sigma'], '.3f'):>5}"
        cells.append(f" {fmt(s['health'], '6.3f'):>6}{'!' if s.get('jump') else ' '}{tracked[1:]}")
    return (
        f"{landing['number']:>4} {utc_minutes(landing['order_utc']):<16} {fmt(landing['sink_rate'], '5.2f'):>5} "
        f"{fmt(landing['peak_load_factor'], '5.2f'):>5} {'yes' if landing['hard_landing'] else '':<4}" + "".join(cells)
    )


def _cmd_ack(args: argparse.Namespace) -> int:
    """``gearmon ack TAIL``: record an inspection after hard landings."""
    from gearmon.fleet.store import open_store

    with open_store(args.db, create=False) as store:
        count = store.ack(args.tail, args.note)
        print(f"{args.tail}: inspection recorded; {count} hard landing(s) acknowledged")
        print(status_text(store.status(args.tail)))
    return 0


def _cmd_service(args: argparse.Namespace) -> int:
    """``gearmon service TAIL STRUT``: record a strut's service; its track restarts there."""
    from gearmon.fleet.store import open_store

    with open_store(args.db, create=False) as store:
        done = store.service(args.tail, args.strut, health=args.health, note=args.note, utc=args.utc)
        print(f"{args.tail}: {args.strut} serviced at {done['utc']} (health {done['health']:g}); its track restarts there")
        print(status_text(store.status(args.tail)))
    return 0


def _cmd_remove(args: argparse.Namespace) -> int:
    """``gearmon remove TAIL LOG``: take a log out of the history (audited)."""
    from gearmon.fleet.store import open_store

    with open_store(args.db, create=False) as store:
        gone = store.remove(args.tail, args.log, note=args.note)
        print(
            f"{args.tail}: removed log {gone['path']} (SHA-256 {gone['sha256'][:12]}...) with {gone['landings']} landing(s); "
            "recorded in the removals table, tracks recomputed; ingesting it again is refused until `gearmon restore`"
        )
        print(status_text(store.status(args.tail)))
    return 0


def _cmd_restore(args: argparse.Namespace) -> int:
    """``gearmon restore TAIL LOG``: lift a removal, so that ``gearmon ingest`` takes the log again."""
    from gearmon.fleet.store import open_store

    with open_store(args.db, create=False) as store:
        back = store.restore(args.tail, args.log, note=args.note)
    print(
        f"{args.tail}: removal of {back['path']} (SHA-256 {back['sha256'][:12]}...) lifted; ingest it again to store its "
        f"{back['landings']} landing(s): gearmon ingest {back['path']} --tail {args.tail}"
    )
    return 0


def _cmd_db_copy(args: argparse.Namespace) -> int:
    """``gearmon db copy SRC DST``: the whole fleet copied, rows per table printed."""
    from gearmon.fleet.copy import copy_store

    counts = copy_store(args.src, args.dst, replace=args.replace)
    print(f"{'table':<12} {'source':>9} {'target':>9}")
    for table, (src, dst) in counts.items():
        print(f"{table:<12} {src:>9} {dst:>9}")
    total = sum(s for s, _ in counts.values())
    print(f"gearmon db copy: {total} row(s) in {len(counts)} tables copied, counts equal on both sides")
    return 0


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``status``, ``history``, ``ack``, ``service``, ``remove`` and ``restore`` to the sub-commands ``sub``."""
    db = db_parent()
    sta = sub.add_parser(
        "status",
        parents=[db],
        help="fleet table worst first, or one airframe's struts",
        description="Without TAIL: every airframe, worst first (INSPECT, SERVICE, WATCH, OK, NO DATA). With TAIL: each "
        "strut's tracked health +- 1 sigma, drift per 100 landings, the landings left until the service threshold "
        "(90 % interval) and its status. JSON keys: docs/fleet.md.",
    )
    sta.add_argument("tail", nargs="?", type=tail_option, metavar="TAIL", help="one airframe (trimmed, upper case)")
    sta.add_argument("--json", action="store_true", help="print JSON (docs/fleet.md)")
    sta.set_defaults(func=_cmd_status)

    his = sub.add_parser(
        "history",
        parents=[db],
        help="every stored landing of an airframe with measured and tracked health per strut",
        description="Every landing of the airframe in flight order (by the touchdown's UTC): sink rate, load factor, "
        "hard flag, and per strut the identified health and the tracked health +- 1 sigma after it. JSON adds the "
        "innovation check, the log's SHA-256, the maintenance actions and removed logs (docs/fleet.md).",
    )
    his.add_argument("tail", type=tail_option, metavar="TAIL", help="the airframe (trimmed, upper case)")
    his.add_argument("--strut", metavar="NAME", help="only this strut")
    his.add_argument("--json", action="store_true", help="print JSON (docs/fleet.md)")
    his.set_defaults(func=_cmd_history)

    ack = sub.add_parser(
        "ack",
        parents=[db],
        help="record that the airframe was inspected after its hard landing(s): clears INSPECT",
        description="Records an inspection with its UTC and --note; the hard landings stored so far no longer set "
        "INSPECT (a later one, even from an older flight, does again; docs/fleet.md).",
    )
    ack.add_argument("tail", type=tail_option, metavar="TAIL", help="the airframe (trimmed, upper case)")
    ack.add_argument("--note", help="what the inspection found (stored with it)")
    ack.set_defaults(func=_cmd_ack)

    svc = sub.add_parser(
        "service",
        parents=[db],
        help="record that a strut was serviced or replaced: its tracked health restarts from --health",
        description="Records a maintenance action with its UTC in the fleet database (table maintenance); landings "
        "after it are tracked from the serviced health +- 0.05, landings before it keep their history. The report "
        "lists the actions (docs/fleet.md).",
    )
    svc.add_argument("tail", type=tail_option, metavar="TAIL", help="the airframe (trimmed, upper case)")
    svc.add_argument("strut", metavar="STRUT", help="the strut serviced (a name as `gearmon status TAIL` lists)")
    svc.add_argument(
        "--health", type=positive_float, default=1.0, help="damper health as serviced, a2 relative to nominal [-] (default 1.0)"
    )
    svc.add_argument("--note", help="what was done (stored with the action)")
    svc.add_argument("--utc", type=utc_option, metavar="ISO8601", help="when it was done (default now; no zone: UTC)")
    svc.set_defaults(func=_cmd_service)

    rmv = sub.add_parser(
        "remove",
        parents=[db],
        help="take a log out of an airframe's history and recompute its tracks (audited)",
        description="Deletes the log's landings and assessments from the tracks; the log's rows are kept as JSON in "
        "the removals table with the time and --note. LOG is the SHA-256 (at least 8 leading hex digits, as "
        "`gearmon history TAIL --json` gives it) or the log's path.",
    )
    rmv.add_argument("tail", type=tail_option, metavar="TAIL", help="the airframe (trimmed, upper case)")
    rmv.add_argument("log", metavar="LOG_SHA_OR_PATH", help="the log: its SHA-256 (or a unique prefix) or its path")
    rmv.add_argument("--note", help="why it is removed (stored with the removal)")
    rmv.set_defaults(func=_cmd_remove)

    _add_restore(sub, db)


def _add_restore(sub: argparse._SubParsersAction[argparse.ArgumentParser], db: argparse.ArgumentParser) -> None:
    """Add ``restore`` to the sub-commands ``sub``."""
    rst = sub.add_parser(
        "restore",
        parents=[db],
        help="lift a log's removal: `gearmon ingest` refuses a removed log until then",
        description="A log taken out by `gearmon remove` is remembered (its SHA-256): ingesting it again is refused "
        "(exit 9) so that a bulk re-ingest does not bring it back. `restore` lifts that; the next `gearmon ingest` of "
        "the log stores it again. LOG as for `remove`: the SHA-256 (8 or more leading hex digits), the recorded path "
        "or the file.",
    )
    rst.add_argument("tail", type=tail_option, metavar="TAIL", help="the airframe (trimmed, upper case)")
    rst.add_argument("log", metavar="LOG_SHA_OR_PATH", help="the removed log: its SHA-256 (or a unique prefix) or its path")
    rst.add_argument("--note", help="why it comes back (stored with the removal)")
    rst.set_defaults(func=_cmd_restore)


def add_db_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``db`` (``db copy``) to the sub-commands ``sub``."""
    dbs = sub.add_parser(
        "db",
        help="fleet database tools: copy a whole fleet between SQLite and PostgreSQL",
        description="Tools on whole fleet databases (docs/fleet.md).",
    )
    db_sub = dbs.add_subparsers(dest="db_command", required=True, metavar="ACTION")
    dbc = db_sub.add_parser(
        "copy",
        help="copy every table from SRC to DST (SQLite file or postgresql:// URL, either way)",
        description="Copies the whole fleet history (airframes, logs, landings, assessments, tracks, inspections, "
        "maintenance, removals; ids kept) from SRC into DST in one transaction, then checks and prints the rows per "
        "table on both sides. DST is created as `gearmon ingest` creates a database (a PostgreSQL database must "
        "exist, empty); a DST that already holds a fleet is refused unless --replace.",
    )
    dbc.add_argument("src", metavar="SRC", help="source fleet database: a SQLite file or a postgresql:// URL")
    dbc.add_argument("dst", metavar="DST", help="target: a SQLite file (created) or an empty postgresql:// database")
    dbc.add_argument("--replace", action="store_true", help="delete what DST holds first (in the same transaction)")
    dbc.set_defaults(func=_cmd_db_copy)

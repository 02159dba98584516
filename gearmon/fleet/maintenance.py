"""Maintenance records of the fleet store: inspections (``gearmon ack``), strut services and log removals.

Each is one write transaction under the airframe's lock; a service or a removal then rebuilds the
airframe's tracks (:func:`gearmon.fleet.tracks.rebuild`). :class:`gearmon.fleet.store.Store`'s
``ack``, ``service`` and ``remove`` call these.
"""

from __future__ import annotations

import datetime as dt
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gearmon.core.errors import StoreError
from gearmon.core.jsonable import clean
from gearmon.fleet import tracking as hl
from gearmon.fleet import tracks as tk
from gearmon.fleet.location import file_digest
from gearmon.fleet.rows import row_dict, unix, utc_now
from gearmon.fleet.tails import normalize_tail

if TYPE_CHECKING:
    from gearmon.fleet.store import Store

#: (tail, UTC) of the latest removal of a log (by SHA-256) not lifted by ``gearmon restore``: re-ingest refuses it.
REMOVED_SQL = (
    "SELECT a.tail, r.utc FROM removals r JOIN airframes a ON a.id = r.airframe_id "
    "WHERE r.sha256 = ? AND r.restored_utc IS NULL ORDER BY r.id DESC"
)


def ack(store: Store, tail: str, note: str | None = None) -> int:
    """Record an inspection of the airframe: its hard landings so far are acknowledged.

    Returns
    -------
    int
        The number of hard landings this acknowledged.
    """
    tail = normalize_tail(tail)
    airframe_id, _, _ = store._airframe(tail)
    with store.transaction() as db:
        store._lock("tail", tail)
        sql = "SELECT MAX(landing_upto) FROM inspections WHERE airframe_id = ?"
        upto_before = db.execute(sql, (airframe_id,)).fetchone()[0]
        upto = db.execute("SELECT MAX(id) FROM landings WHERE airframe_id = ?", (airframe_id,)).fetchone()[0] or 0
        count = db.execute(
            "SELECT COUNT(*) FROM landings WHERE airframe_id = ? AND hard_landing <> 0 AND id > ?",
            (airframe_id, upto_before or 0),
        ).fetchone()[0]
        db.execute(
            "INSERT INTO inspections (airframe_id, utc, landing_upto, note) VALUES (?, ?, ?, ?)",
            (airframe_id, utc_now(), upto, note),
        )
    return int(count)


def service(
    store: Store, tail: str, strut: str, *, health: float = 1.0, note: str | None = None, utc: float | None = None
) -> dict[str, Any]:
    """Record a maintenance action on a strut: its track restarts from ``health`` at ``utc``.

    Parameters
    ----------
    tail, strut : str
        The airframe and one of its assessed struts.
    health : float
        The strut's health as serviced (1.0: as new). [-]
    note : str, optional
        What was done.
    utc : float, optional
        When (UNIX); default now. Landings ordered after it start from the restarted state. [s]

    Returns
    -------
    dict
        The stored action (the keys of ``history``'s ``maintenance``).
    """
    tail = normalize_tail(tail)
    airframe_id, _, _ = store._airframe(tail)
    names = [
        n
        for (n,) in store.db.execute(
            "SELECT DISTINCT a.strut FROM assessments a JOIN landings l ON l.id = a.landing_id WHERE l.airframe_id = ?",
            (airframe_id,),
        )
    ]
    if strut not in names:
        raise StoreError(f"{tail} has no strut {strut!r} in {store.path} (struts: {', '.join(sorted(names)) or 'none yet'})")
    hl.restart(hl.TrackState.prior(), health)  # the health's domain, checked before anything is written
    now = utc_now()
    when = unix(now) if utc is None else float(utc)
    if not math.isfinite(when):
        raise StoreError(f"the time of the action must be a finite UTC, got {utc!r}")
    iso = dt.datetime.fromtimestamp(when, dt.UTC).isoformat(timespec="seconds")
    with store.transaction() as db:
        store._lock("tail", tail)
        action_id = store.dialect.insert_id(
            db,
            "INSERT INTO maintenance (airframe_id, strut, kind, utc, order_utc, health, note, recorded_utc) "
            "VALUES (?, ?, 'service', ?, ?, ?, ?, ?)",
            (airframe_id, strut, iso, when, health, note, now),
        )
        tk.rebuild(db, airframe_id)
    row = {"id": action_id, "strut": strut, "kind": "service", "utc": iso, "order_utc": when, "health": health}
    return row | {"note": note, "recorded_utc": now}


def remove(store: Store, tail: str, log: str, note: str | None = None) -> dict[str, Any]:
    """Take a log out of an airframe's history and recompute its tracks; the removal is audited.

    Parameters
    ----------
    tail : str
        The airframe.
    log : str
        The log's SHA-256 (hex, or a unique prefix of at least 8 digits), or its path (as stored,
        or a file whose SHA-256 is stored).
    note : str, optional
        Why.

    Returns
    -------
    dict
        The audit row: ``sha256``, ``path``, ``landings`` (the count removed), ``utc``.

    Raises
    ------
    StoreError
        No such log of this tail, or a prefix that several logs share.
    """
    tail = normalize_tail(tail)
    airframe_id, _, _ = store._airframe(tail)
    rows = store.db.execute("SELECT id, sha256, path FROM logs WHERE airframe_id = ?", (airframe_id,)).fetchall()
    text = log.strip().lower()
    found = [r for r in rows if len(text) >= 8 and all(c in "0123456789abcdef" for c in text) and r[1].startswith(text)]
    if not found:
        resolved = str(Path(log).expanduser().resolve())
        found = [r for r in rows if r[2] in (log, resolved)]
    if not found and Path(log).is_file():
        digest = file_digest(log)[0]
        found = [r for r in rows if r[1] == digest]
    if len(found) > 1:
        raise StoreError(f"{log!r} matches {len(found)} logs of {tail} in {store.path}: give more of the SHA-256")
    if not found:
        raise StoreError(f"{tail} has no log {log!r} in {store.path} (give its SHA-256, as `gearmon history` lists, or path)")
    log_id, digest, path = found[0]
    now = utc_now()
    with store.transaction() as db:
        store._lock("tail", tail)
        if db.execute("SELECT 1 FROM logs WHERE id = ?", (log_id,)).fetchone() is None:
            raise StoreError(f"{tail}'s log {path} was removed by another process meanwhile; nothing done")
        detail = {
            "log": row_dict(db, "SELECT * FROM logs WHERE id = ?", log_id)[0],
            "landings": row_dict(db, "SELECT * FROM landings WHERE log_id = ?", log_id),
            "assessments": row_dict(
                db, "SELECT * FROM assessments WHERE landing_id IN (SELECT id FROM landings WHERE log_id = ?)", log_id
            ),
        }
        count = len(detail["landings"])
        db.execute(
            "INSERT INTO removals (airframe_id, utc, sha256, path, landings, note, detail) VALUES (?, ?, ?, ?, ?, ?, ?)",
            (airframe_id, now, digest, path, count, note, json.dumps(clean(detail))),
        )
        db.execute("DELETE FROM logs WHERE id = ?", (log_id,))
        tk.rebuild(db, airframe_id)
    return {"sha256": digest, "path": path, "landings": count, "utc": now, "note": note}


def restore(store: Store, tail: str, log: str, note: str | None = None) -> dict[str, Any]:
    """Lift the removals of a log: ``gearmon ingest`` takes it again (it refuses a removed log until then).

    Parameters
    ----------
    tail : str
        The airframe the log was removed from.
    log : str
        The removed log's SHA-256 (hex, or a unique prefix of at least 8 digits), its recorded path, or
        a file whose SHA-256 was removed.
    note : str, optional
        Why (appended to the removal's note).

    Returns
    -------
    dict
        ``sha256``, ``path``, ``landings`` (removed with it), ``utc`` (of the restore).

    Raises
    ------
    StoreError
        No removal of such a log from this tail (or it is restored already), or a prefix that several share.
    """
    tail = normalize_tail(tail)
    airframe_id, _, _ = store._airframe(tail)
    rows = store.db.execute(
        "SELECT id, sha256, path, landings, note FROM removals WHERE airframe_id = ? AND restored_utc IS NULL", (airframe_id,)
    ).fetchall()
    text = log.strip().lower()
    found = [r for r in rows if len(text) >= 8 and all(c in "0123456789abcdef" for c in text) and r[1].startswith(text)]
    if not found:
        found = [r for r in rows if r[2] in (log, str(Path(log).expanduser().resolve()))]
    if not found and Path(log).is_file():
        digest = file_digest(log)[0]
        found = [r for r in rows if r[1] == digest]
    if len({r[1] for r in found}) > 1:
        raise StoreError(f"{log!r} matches {len(found)} removed logs of {tail} in {store.path}: give more of the SHA-256")
    if not found:
        raise StoreError(
            f"{tail} has no removed log {log!r} to restore in {store.path} (`gearmon history {tail} --json` lists removals)"
        )
    now = utc_now()
    with store.transaction() as db:
        store._lock("tail", tail)
        for removal_id, _, _, _, old in found:
            text_note = "; ".join(n for n in (old, f"restore: {note}" if note else None) if n) or None
            db.execute("UPDATE removals SET restored_utc = ?, note = ? WHERE id = ?", (now, text_note, removal_id))
    _, digest, path, count, _ = found[0]
    return {"sha256": digest, "path": path, "landings": count, "utc": now, "note": note}

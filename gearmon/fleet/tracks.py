"""The tracks table: each assessment's tracked health, derived from the stored assessments.

The Kalman filter itself is :mod:`gearmon.fleet.tracking` (pure); this module reads an airframe's
assessments in landing order, applies its maintenance actions and baselines (struts without a
nominal damper, :mod:`gearmon.fleet.baseline`), steps the filter and writes one ``tracks`` row per
assessment. Ingest continues the tracks (:func:`update_tracks`); anything out of order rebuilds them
(:func:`rebuild`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

from gearmon.fleet import backends as bk
from gearmon.fleet import baseline as bl
from gearmon.fleet import tracking as hl
from gearmon.fleet.backends import Connection
from gearmon.fleet.rows import num


def track_rows(db: Connection, airframe_id: int, after: tuple[float, int] | None = None) -> list[tuple[Any, ...]]:
    """(landing_id, order_utc, assessment_id, strut, health, health_sigma) in landing order."""
    sql = (
        "SELECT l.id, l.order_utc, a.id, a.strut, a.health, a.health_sigma FROM landings l "
        "JOIN assessments a ON a.landing_id = l.id WHERE l.airframe_id = ?"
    )
    args: list[Any] = [airframe_id]
    if after is not None:
        sql += " AND (l.order_utc > ? OR (l.order_utc = ? AND l.id > ?))"
        args += [after[0], after[0], after[1]]
    return db.execute(sql + " ORDER BY l.order_utc, l.id, a.strut", args).fetchall()


#: How an assessment whose health is relative to the strut's own baseline shows in its ``detail``.
_BASELINE_DETAIL = '%"health_reference": "baseline"%'


def baseline_readings(db: Connection, airframe_id: int) -> dict[str, list[tuple[int, bl.Reading]]]:
    """Per strut without a nominal damper: (assessment_id, reading) in landing order (empty for none)."""
    out: dict[str, list[tuple[int, bl.Reading]]] = {}
    for assessment_id, strut, order, detail in db.execute(
        "SELECT a.id, a.strut, l.order_utc, a.detail FROM assessments a JOIN landings l ON l.id = a.landing_id "
        "WHERE l.airframe_id = ? AND a.detail LIKE ? ORDER BY l.order_utc, l.id",
        (airframe_id, _BASELINE_DETAIL),
    ):
        d = json.loads(detail)
        reading = bl.Reading(float(order), num(d.get("a2")), num(d.get("a2_sigma")), int(d.get("baseline_landings") or 0))
        out.setdefault(str(strut), []).append((int(assessment_id), reading))
    return out


def baselines(db: Connection, airframe_id: int) -> tuple[dict[int, tuple[float | None, float | None]], dict[str, bl.Baseline]]:
    """Relative health per assessment_id of the airframe's struts without a nominal damper, and each one's baseline.

    Each ``gearmon service`` of such a strut starts its baseline again (:func:`gearmon.fleet.baseline.relative_health`).
    """
    readings = baseline_readings(db, airframe_id)
    if not readings:
        return {}, {}
    actions = maintenance(db, airframe_id, None)
    health: dict[int, tuple[float | None, float | None]] = {}
    current: dict[str, bl.Baseline] = {}
    for strut, rows in readings.items():
        values, current[strut] = bl.relative_health([r for _, r in rows], [o for o, n, _ in actions if n == strut])
        health.update(zip((i for i, _ in rows), values, strict=True))
    return health, current


def with_baselines(db: Connection, airframe_id: int, rows: list[tuple[Any, ...]]) -> list[tuple[Any, ...]]:
    """``track_rows`` with the health of struts without a nominal damper made relative to their baselines."""
    health, _ = baselines(db, airframe_id)
    if not health:
        return rows
    return [r[:4] + health[r[2]] if r[2] in health else r for r in rows]


def _queue_maintenance(db: Connection, airframe_id: int) -> Any:
    """Send the query of the airframe's maintenance actions (None before version 4's tables); read by :func:`_actions`.

    PostgreSQL's pipeline sends it with the statements after it, in one round trip.
    """
    if before_v4(db):
        return None
    return db.execute(
        "SELECT order_utc, strut, health FROM maintenance WHERE airframe_id = ? ORDER BY order_utc, id", (airframe_id,)
    )


def _actions(queued: Any, after: float | None) -> list[tuple[float, str, float]]:
    """(order_utc, strut, health) of the queued actions after ``after`` (all for None), in order."""
    if queued is None:
        return []
    return [(float(o), str(n), float(h)) for o, n, h in queued if after is None or o > after]


def maintenance(db: Connection, airframe_id: int, after: float | None) -> list[tuple[float, str, float]]:
    """(order_utc, strut, health) of the airframe's maintenance actions after ``after`` (all for None), in order."""
    return _actions(_queue_maintenance(db, airframe_id), after)


def apply(actions: list[tuple[float, str, float]], upto: float, states: dict[str, hl.TrackState]) -> None:
    """Restart the struts of the actions done before ``upto`` (removed from ``actions``). [s]"""
    while actions and actions[0][0] < upto:
        _, strut, health = actions.pop(0)
        states[strut] = hl.restart(states.get(strut, hl.TrackState.prior()), health)


def write_tracks(
    db: Connection,
    rows: list[tuple[Any, ...]],
    states: dict[str, hl.TrackState],
    actions: list[tuple[float, str, float]],
) -> None:
    out = []
    for _landing, order, assessment_id, strut, health, sigma in rows:
        apply(actions, float(order), states)
        state = hl.step(states.get(strut, hl.TrackState.prior()), health, sigma)
        states[strut] = state
        out.append(
            (
                assessment_id,
                state.health,
                state.drift,
                state.p_hh,
                state.p_hd,
                state.p_dd,
                state.landings,
                state.assessed,
                num(state.nis),
                int(state.jump),
                state.scale_num,
                state.scale_den,
            )
        )
    if before_v4(db):  # a migration to version 2 or 3 on its way to this one: that version's columns
        db.executemany(upsert_tracks(_TRACK_COLUMNS[:8]), [r[:8] for r in out])
        return
    db.executemany(upsert_tracks(_TRACK_COLUMNS), out)


_TRACK_COLUMNS = (
    "assessment_id", "health", "drift", "p_hh", "p_hd", "p_dd", "landings", "assessed", "nis", "jump", "scale_num", "scale_den"
)  # fmt: skip


def upsert_tracks(columns: Sequence[str]) -> str:
    """Insert or replace a landing's tracked state (the upsert both SQLite and PostgreSQL understand)."""
    update = ", ".join(f"{c} = excluded.{c}" for c in columns[1:])
    return (
        f"INSERT INTO tracks ({', '.join(columns)}) VALUES ({', '.join('?' * len(columns))}) "
        f"ON CONFLICT (assessment_id) DO UPDATE SET {update}"
    )


def before_v4(db: Connection) -> bool:
    """Whether the database is still short of version 4's tables (inside a migration)."""
    return not bk.dialect_of(db).has_table(db, "maintenance")


def rebuild(db: Connection, airframe_id: int) -> None:
    """Recompute every tracked state of an airframe from its stored assessments."""
    db.execute(
        "DELETE FROM tracks WHERE assessment_id IN (SELECT a.id FROM assessments a JOIN landings l ON l.id = a.landing_id "
        "WHERE l.airframe_id = ?)",
        (airframe_id,),
    )
    write_tracks(db, with_baselines(db, airframe_id, track_rows(db, airframe_id)), {}, maintenance(db, airframe_id, None))


def latest_states(db: Connection, airframe_id: int) -> tuple[tuple[float, int] | None, dict[str, hl.TrackState]]:
    """The order key of the airframe's latest tracked landing and each strut's state after it (one query)."""
    rows = db.execute(
        "SELECT l.id, l.order_utc, a.strut, t.health, t.drift, t.p_hh, t.p_hd, t.p_dd, t.landings, t.assessed, t.nis, "
        "t.jump, t.scale_num, t.scale_den "
        "FROM landings l JOIN assessments a ON a.landing_id = l.id JOIN tracks t ON t.assessment_id = a.id "
        "WHERE l.id = (SELECT l2.id FROM landings l2 WHERE l2.airframe_id = ? "
        "AND EXISTS (SELECT 1 FROM assessments a2 JOIN tracks t2 ON t2.assessment_id = a2.id WHERE a2.landing_id = l2.id) "
        "ORDER BY l2.order_utc DESC, l2.id DESC LIMIT 1)",
        (airframe_id,),
    ).fetchall()
    if not rows:
        return None, {}
    states = {
        strut: hl.TrackState(h, d, phh, phd, pdd, n, k, math.nan if nis is None else float(nis), bool(jump), sn, sd)
        for _, _, strut, h, d, phh, phd, pdd, n, k, nis, jump, sn, sd in rows
    }
    return (rows[0][1], rows[0][0]), states


def current_states(db: Connection, airframe_id: int) -> dict[str, hl.TrackState]:
    """Each strut's state now: after the latest tracked landing and any maintenance action since."""
    last, states = latest_states(db, airframe_id)
    if db.execute("SELECT 1 FROM maintenance WHERE airframe_id = ? LIMIT 1", (airframe_id,)).fetchone() is None:
        return states
    if last is None:  # no tracked landing: every action applies to the prior
        states = {}
    apply(maintenance(db, airframe_id, None if last is None else last[0]), math.inf, states)
    return states


def baseline_size(strut: dict[str, Any], frame: Any) -> dict[str, int]:
    """``baseline_landings`` for the ``detail`` of a strut assessed without a nominal damper."""
    return {"baseline_landings": frame.baseline_landings} if strut.get("health_reference") == "baseline" else {}


def assessment_row(landing_id: int, s: dict[str, Any], frame: Any) -> tuple[Any, ...]:
    """One strut's ``assessments`` row from its ``to_dict`` (only an identified reading enters the track)."""
    ok = s["assessable"]
    return (
        landing_id,
        s["name"],
        s["verdict"],
        s["damping_index"],
        s["zeta2"] if ok else None,
        s["zeta2_sigma"] if ok else None,
        s["health"] if ok else None,  # health.step skips None
        s["health_sigma"] if ok else None,
        json.dumps(s | baseline_size(s, frame)),
        s.get("paper_zeta2"),
        s.get("paper_zeta2_sigma"),
        s.get("stiffness_ratio") if ok else None,
        s.get("stiffness_ratio_sigma") if ok else None,
        s.get("fit_quality") if ok else None,
    )


def update_tracks(db: Connection, airframe_id: int, new_orders: Sequence[float], relative: bool = False) -> None:
    """Continue the airframe's tracks over newly stored landings, or rebuild them if any is out of order
    or ``relative`` (the new landings hold struts without a nominal damper: their earlier landings
    enter the track once the baseline is formed, relative to it)."""
    queued = _queue_maintenance(db, airframe_id)  # read with the latest states: one round trip on PostgreSQL
    last, states = latest_states(db, airframe_id)
    if relative or (last is not None and min(new_orders, default=math.inf) < last[0]):
        rebuild(db, airframe_id)
        return
    pending = _actions(queued, None if last is None else last[0])
    write_tracks(db, track_rows(db, airframe_id, last), states, pending)

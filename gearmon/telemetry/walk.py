"""The byte walk shared by the tlog and DataFlash readers: follow frames linked end to start.

Candidates are offsets [bytes] where a frame or record may start; each links to the candidate where
it ends. :func:`_walk_chain` follows those links from where the log begins, resynchronises where the
chain breaks, and reports the runs of skipped bytes (offset, count) [bytes] and a truncated end.
Beside it: grouping indices by message type [-] and the warning that lists skipped runs.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.telemetry.logdata import MAX_LISTED

#: Resynchronisation tries the CRC of at most this many candidates before taking the next. [-]
_ACCEPT_TRIES = 64


def _chain(nxt: NDArray[np.int64], start: int) -> NDArray[np.int64]:
    """The indices reached from ``start`` by following ``nxt`` until -1, in order (pointer doubling)."""
    m = nxt.size
    jump = np.append(np.where(nxt < 0, m, nxt), m)  # m: the sink, which stays put
    members = np.array([start], dtype=np.int64)
    while members[-1] != m:
        ahead = jump[members]  # the next len(members) nodes
        members = np.concatenate([members, ahead])
        jump = jump[jump]
    return members[: int(np.argmax(members == m))]


class _Follower:
    """Chains of ``nxt`` links: pointer doubling for the first few, then a plain loop (many breaks)."""

    DOUBLING = 8

    def __init__(self, nxt: NDArray[np.int64]) -> None:
        self.nxt = nxt
        self.calls = 0
        self.links: list[int] | None = None

    def __call__(self, start: int) -> NDArray[np.int64]:
        self.calls += 1
        if self.calls <= self.DOUBLING:
            return _chain(self.nxt, start)
        if self.links is None:
            self.links = self.nxt.tolist()
        links = self.links
        out = [start]
        k = links[start]
        while k >= 0:
            out.append(k)
            k = links[k]
        return np.asarray(out, dtype=np.int64)


def _resume(cand: NDArray[np.int64], allowed: NDArray[np.int64], pos: int, k: int, accept: Callable[[int], bool] | None) -> int:
    """Resynchronise: the first candidate at or after ``pos`` (and ``k``) that may resume the walk.

    ``allowed`` holds the indices of the candidates that link on (or end the file); ``accept``, if
    given, must hold for one of the next ``_ACCEPT_TRIES`` of them, else the walk takes the one
    after those. Returns the candidate's index, ``cand.size`` if none is left. [-]
    """
    j = int(np.searchsorted(allowed, max(k, int(np.searchsorted(cand, pos)))))
    if accept is not None and j < allowed.size:
        tried = allowed[j : j + _ACCEPT_TRIES].tolist()
        good = next((i for i, h in enumerate(tried) if accept(h)), len(tried))
        j += good if good < len(tried) else len(tried)
    return int(allowed[j]) if j < allowed.size else cand.size


def _walk_chain(
    cand: NDArray[np.int64],
    ends: NDArray[np.int64],
    nxt: NDArray[np.int64],
    resumable: NDArray[np.bool_],
    n: int,
    cut_short: Callable[[int], bool],
    start: int = 0,
    drop_unlinked: bool = False,
    accept: Callable[[int], bool] | None = None,
) -> tuple[NDArray[np.int64], list[tuple[int, int]], bool]:
    """Follow the chain of frames or records linked end to start, resynchronising where it breaks.

    Parameters
    ----------
    cand, ends : numpy.ndarray
        Candidate start offsets (sorted) and where each candidate's frame would end. [bytes]
    nxt : numpy.ndarray
        Index of the candidate starting where each one ends, -1 if none. [-]
    resumable : numpy.ndarray of bool
        Candidates a walk may resume on (they link on, or end the file). [-]
    n : int
        File size. [bytes]
    cut_short : callable
        Whether the unreadable bytes from an offset to the end are a frame cut short (a truncated
        file) rather than skipped garbage.
    start : int
        Where the log's data begins (:func:`_find_start`); the bytes before it are one skipped run. [bytes]
    drop_unlinked : bool
        Drop the last unit of a chain that breaks before the end of the file (it joins the skipped
        run): the bytes after it are foreign, and without a CRC (DataFlash) nothing tells whether
        they began inside it. [-]
    accept : callable, optional
        Whether the walk may resynchronise on a candidate (by index) that ``resumable`` allows:
        a tlog frame must pass its CRC there. [-]

    Returns
    -------
    chain, skips, truncated
        Indices of the candidates on the chain; runs of skipped bytes (offset, count); whether the
        file ends in a cut frame.
    """
    m = cand.size
    pieces: list[NDArray[np.int64]] = []
    skips: list[tuple[int, int]] = []
    truncated = False
    # the byte where the next frame should start, and the next candidate to try
    pos, k = start, int(np.searchsorted(cand, start))
    if start > 0:
        skips.append((0, start))
    follow = _Follower(nxt)
    allowed = np.flatnonzero(resumable)
    while True:
        k = _resume(cand, allowed, pos, k, accept if pos > start else None)
        begin = int(cand[k]) if k < m else n
        if begin > pos:
            if k >= m and cut_short(pos):
                truncated = True
            else:
                skips.append((pos, begin - pos))
        if k >= m:
            break
        piece = follow(k)
        last = int(piece[-1])
        pos, k = int(ends[last]), last + 1
        if pos > n:  # the file ends inside the chain's last unit
            truncated, piece = True, piece[:-1]
        elif pos < n and drop_unlinked and not cut_short(pos):
            piece, pos = piece[:-1], int(cand[last])
        if piece.size:
            pieces.append(piece)
        if pos >= n:
            break
    chain = np.concatenate(pieces) if pieces else np.zeros(0, dtype=np.int64)
    return chain, skips, truncated


#: Candidate scans run over chunks of this many bytes: their boolean temporaries stay small. [bytes]
SCAN_CHUNK = 1 << 18


def _pairs(buf: NDArray[np.uint8], first: int, second: int, stop: int) -> NDArray[np.int64]:
    """Offsets ``i < stop`` where ``buf[i] == first`` and ``buf[i + 1] == second``, scanned by chunks;
    32-bit below 2 GiB (half the working set of the walk's candidate arrays; typed as int64). [bytes]"""
    found = []
    for at in range(0, max(stop, 0), SCAN_CHUNK):
        end = min(at + SCAN_CHUNK, stop)
        hit = buf[at:end] == first
        hit &= buf[at + 1 : end + 1] == second
        found.append(np.flatnonzero(hit) + at)
    kind = np.int32 if buf.size < 2**31 - 1 else np.int64
    out = np.concatenate(found).astype(kind) if found else np.zeros(0, dtype=kind)
    return out  # type: ignore[return-value]


def _groups(keys: NDArray[np.integer[Any]], mask: NDArray[np.bool_]) -> dict[int, NDArray[np.int64]]:
    """Indices where ``mask`` holds, grouped by key, each group in index order."""
    idx = np.flatnonzero(mask)
    sub = keys[idx]
    if sub.size and 0 <= sub.min() and sub.max() < 1 << 16:
        sub = sub.astype(np.uint16)  # numpy's stable sort of 16-bit keys is a radix sort
    order = idx[np.argsort(sub, kind="stable")]
    values, starts = np.unique(keys[order], return_index=True)
    return {int(v): part for v, part in zip(values.tolist(), np.split(order, starts[1:]))}


def _skips_warning(skips: list[tuple[int, int]], what: str) -> list[str]:
    if not skips:
        return []
    listed = ", ".join(f"{n} at byte {at}" for at, n in skips[:MAX_LISTED])
    more = f" and {len(skips) - MAX_LISTED} more runs" if len(skips) > MAX_LISTED else ""
    total = sum(n for _, n in skips)
    return [f"skipped {total} bytes that are not {what} ({listed}{more})"]

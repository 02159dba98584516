"""The byte walk shared by the tlog and DataFlash readers: follow frames linked end to start.

Candidates are offsets [bytes] where a frame or record may start; each links to the candidate where
it ends. :func:`_walk_chain` follows those links from where the log begins, resynchronises where the
chain breaks, and reports the runs of skipped bytes (offset, count) [bytes] and a truncated end.
Beside it: grouping indices by message type [-] and the warning that lists skipped runs.
"""

from __future__ import annotations

import array
import contextlib
import mmap
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.telemetry.logdata import MAX_LISTED

#: Resynchronisation tries the CRC of at most this many candidates before taking the next. [-]
_ACCEPT_TRIES = 64


def _chain(nxt: NDArray[np.int64], start: int) -> NDArray[np.int64]:
    """The indices reached from ``start`` by following ``nxt`` until -1, in order (pointer doubling:
    the chain's first ``L`` members give the next ``L`` through the links ``L`` steps ahead). The
    members fill one preallocated array of the links' own width (32-bit below 2**31 candidates),
    not a list of growing copies: the walk's working set (typed as int64)."""
    m = nxt.size
    kind = nxt.dtype if np.issubdtype(nxt.dtype, np.integer) and nxt.dtype.itemsize >= 4 else np.dtype(np.int64)
    jump = np.empty(m + 1, dtype=kind)
    np.copyto(jump[:m], nxt)
    jump[:m][nxt < 0] = m  # m: the sink, which stays put
    jump[m] = m
    # a chain has at most m members, so the sink is at position m at the latest: m + 1 places do
    members = np.empty(m + 1, dtype=kind)
    members[0] = start
    length = 1
    while members[length - 1] != m:
        k = min(length, m + 1 - length)  # the last round fills the array up to the sink
        np.take(jump, members[:k], out=members[length : length + k])
        length += k
        jump = jump[jump]
    return members[: int(np.argmax(members[:length] == m))]  # its own width, like _pairs' offsets


class _Follower:
    """Chains of ``nxt`` links: pointer doubling for the first few, then a plain loop (many breaks)."""

    DOUBLING = 8

    def __init__(self, nxt: NDArray[np.int64]) -> None:
        self.nxt = nxt
        self.calls = 0
        self.links: array.array[int] | None = None

    def __call__(self, start: int) -> NDArray[np.int64]:
        self.calls += 1
        if self.calls <= self.DOUBLING:
            return _chain(self.nxt, start)
        if self.links is None:
            # a typed array, not a list: a list of Python ints costs 36 bytes a candidate (0.9 x a
            # DataFlash file), this 8; indexing it is as fast
            self.links = array.array("q", self.nxt.astype(np.int64).tobytes())
        links = self.links
        out = array.array("q", [start])
        k = links[start]
        while k >= 0:
            out.append(k)
            k = links[k]
        return np.frombuffer(out, dtype=np.int64).copy()


def _resume(
    cand: NDArray[np.int64], allowed: NDArray[np.int64] | None, pos: int, k: int, accept: Callable[[int], bool] | None
) -> int:
    """Resynchronise: the first candidate at or after ``pos`` (and ``k``) that may resume the walk.

    ``allowed`` holds the indices of the candidates that link on (or end the file), None if every
    candidate may (then no array of all indices is built); ``accept``, if given, must hold for one
    of the next ``_ACCEPT_TRIES`` of them, else the walk takes the one after those. Returns the
    candidate's index, ``cand.size`` if none is left. [-]
    """
    first = max(k, int(np.searchsorted(cand, pos)))
    size = cand.size if allowed is None else allowed.size
    j = min(first, size) if allowed is None else int(np.searchsorted(allowed, first))
    if accept is not None and j < size:
        tried = list(range(j, min(j + _ACCEPT_TRIES, size))) if allowed is None else allowed[j : j + _ACCEPT_TRIES].tolist()
        good = next((i for i, h in enumerate(tried) if accept(h)), len(tried))
        j += good if good < len(tried) else len(tried)
    if j >= size:
        return cand.size
    return j if allowed is None else int(allowed[j])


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
    allowed = None if bool(resumable.all()) else _indices(resumable)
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


def _offset_kind(n: int) -> type[np.signedinteger[Any]]:
    """32-bit offsets and indices below 2 GiB (half the working set of the walk's arrays), else 64. [-]"""
    return np.int32 if n < 2**31 - 1 else np.int64


def _scan(n: int, hits: Callable[[int, int], NDArray[np.bool_]], kind: type[np.signedinteger[Any]]) -> NDArray[np.int64]:
    """The positions ``i < n`` where ``hits(at, end)`` (a mask of positions ``at..end-1``) holds, by
    chunks of ``SCAN_CHUNK``, each chunk's positions cast to ``kind`` at once: no whole-file
    boolean temporary, no 64-bit index array of all hits (typed as int64). [-]"""
    found = [(np.flatnonzero(hits(at, min(at + SCAN_CHUNK, n))) + at).astype(kind) for at in range(0, max(n, 0), SCAN_CHUNK)]
    return np.concatenate(found) if found else np.zeros(0, dtype=kind)


def _indices(mask: NDArray[np.bool_]) -> NDArray[np.int64]:
    """``np.flatnonzero(mask)`` in ``_offset_kind`` (chunked: no 64-bit temporary of every index). [-]"""
    return _scan(mask.size, lambda at, end: mask[at:end], _offset_kind(mask.size))


def _pairs(buf: NDArray[np.uint8], first: int, second: int, stop: int) -> NDArray[np.int64]:
    """Offsets ``i < stop`` where ``buf[i] == first`` and ``buf[i + 1] == second``, scanned by chunks;
    32-bit below 2 GiB (half the working set of the walk's candidate arrays; typed as int64). [bytes]"""

    def hits(at: int, end: int) -> NDArray[np.bool_]:
        hit = buf[at:end] == first
        hit &= buf[at + 1 : end + 1] == second
        return hit

    return _scan(max(stop, 0), hits, _offset_kind(buf.size))


def _links(cand: NDArray[np.int64], ends: NDArray[np.int64]) -> NDArray[np.int64]:
    """Index of the candidate starting where each one ends, -1 if none, in the candidates' width
    (``searchsorted`` by chunks: no 64-bit array of every link). [-]"""
    m = cand.size
    nxt = np.empty(m, dtype=cand.dtype)
    step = SCAN_CHUNK // 4
    for at in range(0, m, step):
        e = ends[at : at + step]
        link = np.searchsorted(cand, e)
        ok = (link < m) & (cand[np.minimum(link, max(m - 1, 0))] == e)
        nxt[at : at + step] = np.where(ok, link, -1)
    return nxt


def _groups(keys: NDArray[np.integer[Any]], mask: NDArray[np.bool_]) -> dict[int, NDArray[np.int64]]:
    """Indices where ``mask`` holds, grouped by key, each group in index order (``_offset_kind``)."""
    idx = _indices(mask)
    sub = keys[idx]
    if sub.size and 0 <= sub.min() and sub.max() < 1 << 16:
        sub = sub.astype(np.uint16)  # numpy's stable sort of 16-bit keys is a radix sort
    order = np.argsort(sub, kind="stable")
    idx, sub = idx[order], sub[order]
    del order
    if not idx.size:
        return {}
    starts = np.flatnonzero(sub[1:] != sub[:-1]) + 1  # sorted: each key's run starts where it changes
    values = sub[np.concatenate([[0], starts])]
    return {int(v): part for v, part in zip(values.tolist(), np.split(idx, starts))}


def _skips_warning(skips: list[tuple[int, int]], what: str) -> list[str]:
    if not skips:
        return []
    listed = ", ".join(f"{n} at byte {at}" for at, n in skips[:MAX_LISTED])
    more = f" and {len(skips) - MAX_LISTED} more runs" if len(skips) > MAX_LISTED else ""
    total = sum(n for _, n in skips)
    return [f"skipped {total} bytes that are not {what} ({listed}{more})"]


#: A mapped log is scanned and decoded by spans of at most this many bytes, each span's pages let
#: go after it (:func:`release`): the file's bytes never all resident at once. [bytes]
SPAN = 1 << 23
#: Spans are a sixteenth of the file, within ``MIN_SPAN`` and ``SPAN``: the per-span temporaries of
#: a small log stay a fraction of it too (the tlog CRC's are about 2 bytes per byte of the span),
#: and a small log is not cut into so many spans that their overhead shows. [bytes]
MIN_SPAN = 1 << 19


def span_of(n: int) -> int:
    """The span of a file of ``n`` bytes: ``n / 16`` within ``MIN_SPAN`` (512 KiB) and ``SPAN`` (8 MiB). [bytes]"""
    return int(min(SPAN, max(MIN_SPAN, n // 16)))


def release(data: Any, start: int, stop: int) -> None:
    """Let the pages of ``data[start:stop]`` go when ``data`` is a map of the file (``madvise``
    ``MADV_DONTNEED``: they are read again from the page cache if touched); nothing for bytes. [bytes]"""
    advise = getattr(mmap, "MADV_DONTNEED", None)
    if not isinstance(data, mmap.mmap) or advise is None:
        return
    first = start - start % mmap.PAGESIZE
    stop = min(stop, len(data))
    if stop > first:
        with contextlib.suppress(OSError, ValueError):
            data.madvise(advise, first, stop - first)


def by_span(data: Any, offs: NDArray[np.int64], span: int | None = None) -> Iterator[tuple[int, int]]:
    """``(lo, hi)``: the slice of the sorted offsets ``offs`` [bytes] in each span of ``span`` bytes
    (default :func:`span_of` the file's size) of the file, in file order; each span's pages let go (:func:`release`)
    once the caller has used its slice. Empty spans are not given. [-]"""
    n = len(data)
    span = span or span_of(n)
    bounds = np.arange(0, n + span, span, dtype=np.int64)
    cut = np.searchsorted(offs, bounds)
    for j in range(bounds.size - 1):
        lo, hi = int(cut[j]), int(cut[j + 1])
        if hi > lo:
            yield lo, hi
        release(data, int(bounds[j]), int(bounds[j + 1]))

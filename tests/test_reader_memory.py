"""The readers' lean working set (issues 25/28): the walk's 32-bit helpers against plain references,
and a DataFlash log read from a map of the file (span by span, pages let go) equal to the same
bytes read whole. The memory itself is measured in scripts/bench_readers.py --memory, not here."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from gearmon.telemetry import dataflash, walk
from gearmon.telemetry.readers import DEFAULT_MESSAGES, read_log

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT.parent / "shared" / "logs" / "beastayyg_sample.bin"


def _forward_links(rng: np.random.Generator, m: int) -> np.ndarray:
    """A random forward-linked candidate graph of ``m`` nodes (-1: the chain breaks), 32-bit."""
    nxt = np.full(m, -1, dtype=np.int32)
    for i in range(m - 1):
        if rng.random() < 0.9:
            nxt[i] = int(rng.integers(i + 1, min(m, i + 4)))
    return nxt


def test_chain_equals_following_the_links_one_by_one():
    """Pointer doubling into one preallocated array gives the chain a plain loop follows, on 300
    random graphs (chains of 1 node to the whole graph, the last round cut at the array's end)."""
    rng = np.random.default_rng(5)
    for _ in range(300):
        m = int(rng.integers(1, 300))
        nxt = _forward_links(rng, m)
        start = int(rng.integers(0, m))
        want = [start]
        while nxt[want[-1]] >= 0:
            want.append(int(nxt[want[-1]]))
        assert walk._chain(nxt, start).tolist() == want
    full = np.arange(1, 1025, dtype=np.int32)
    full[-1] = -1  # one chain through all 1,024 nodes: the doubling's last round fills the array exactly
    assert walk._chain(full, 0).tolist() == list(range(1024))


def test_links_groups_and_scan_against_numpy():
    """_links as searchsorted and an equality test; _groups as a stable grouping by key; _scan as
    flatnonzero; over several chunks (SCAN_CHUNK is 262,144)."""
    rng = np.random.default_rng(6)
    cand = np.unique(rng.integers(0, 10**7, 600_000)).astype(np.int32)
    ends = cand + rng.integers(1, 60, cand.size).astype(np.int32)
    link = np.searchsorted(cand, ends)
    want = np.where((link < cand.size) & (cand[np.minimum(link, cand.size - 1)] == ends), link, -1)
    assert np.array_equal(walk._links(cand, ends), want)
    keys = rng.integers(0, 40, cand.size).astype(np.uint8)
    mask = rng.random(cand.size) < 0.7
    groups = walk._groups(keys, mask)
    assert sorted(groups) == sorted(np.unique(keys[mask]).tolist())
    for k, idx in groups.items():
        assert np.array_equal(idx, np.flatnonzero(mask & (keys == k)))
    assert np.array_equal(walk._indices(mask), np.flatnonzero(mask))


@pytest.mark.skipif(not SOURCE.is_file(), reason=f"the real flight logs are not at {SOURCE.parent} (../shared/logs)")
def test_mapped_dataflash_equals_the_bytes_read_whole(tmp_path, monkeypatch):
    """A 3 MB built DataFlash log read by read_log (a map of the file, scanned and decoded in spans
    of 256 kB here so that records straddle span ends) gives every stream, field, time, segment,
    parameter and warning exactly as the reader on the file's bytes in one piece."""
    sys.path.insert(0, str(ROOT / "scripts"))
    from bench_analyze import build_dataflash

    path = tmp_path / "built.bin"
    build_dataflash(SOURCE, path, 3_000_000)
    monkeypatch.setattr(dataflash, "_DF_SPAN", 1 << 18)
    mapped = read_log(path)
    whole = dataflash._read_dataflash(path, path.read_bytes(), dict(DEFAULT_MESSAGES), False, 0)
    assert (mapped.duration, mapped.bad_packets, mapped.warnings, mapped.parameters) == (
        whole.duration, whole.bad_packets, whole.warnings, whole.parameters,
    )  # fmt: skip
    assert list(mapped.streams) == list(whole.streams)
    for name, s in whole.streams.items():
        m = mapped.streams[name]
        assert np.array_equal(m.t, s.t, equal_nan=True) and np.array_equal(m.segment, s.segment), name
        assert list(m.fields) == list(s.fields), name
        for k, v in s.fields.items():
            assert m.fields[k].dtype == v.dtype and np.array_equal(m.fields[k], v, equal_nan=v.dtype.kind == "f"), (name, k)

"""A calibration cache on disk: one ``.npz`` file per calibration, keyed by its parameters.

Calibrations are pure functions of their parameters (``gearmon.core.assess`` derives the key), so a
cached one is exactly the one that would be computed. The folder is ``$GEARMON_CACHE`` if set,
else ``$XDG_CACHE_HOME/gearmon`` or ``~/.cache/gearmon``. Files are written atomically (temporary
file, then rename); an unreadable or foreign file is ignored and recomputed, never trusted.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator, MutableMapping
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.core.calibration import Calibration

#: Bump when the stored layout changes; older files are then ignored.
LAYOUT = 1


def default_dir() -> Path:
    """The cache folder for this user (see the module notes)."""
    explicit = os.environ.get("GEARMON_CACHE")
    if explicit:
        return Path(explicit).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "gearmon"


class CalibrationCache(MutableMapping[str, Calibration]):
    """Calibrations stored as ``<folder>/<key>.npz``.

    Parameters
    ----------
    folder : pathlib.Path, optional
        Where the files live (default :func:`default_dir`); created on the first write.
    """

    def __init__(self, folder: Path | None = None) -> None:
        self.folder = default_dir() if folder is None else Path(folder)
        self._memory: dict[str, Calibration] = {}

    def _path(self, key: str) -> Path:
        return self.folder / f"{key}.npz"

    def __getitem__(self, key: str) -> Calibration:
        if key in self._memory:
            return self._memory[key]
        path = self._path(key)
        try:
            with np.load(path, allow_pickle=False) as data:
                if int(data["layout"]) != LAYOUT:
                    raise KeyError(key)
                cases = {name[len("case_") :]: np.array(data[name]) for name in data.files if name.startswith("case_")}
                cal = Calibration(
                    parameter=str(data["parameter"]),
                    grid=np.array(data["grid"]),
                    index=np.array(data["index"]),
                    cases=cases,
                    omega2=float(data["omega2"]),
                    mu=float(data["mu"]),
                    fs=float(data["fs"]),
                    duration=float(data["duration"]),
                    alpha=float(data["alpha"]),
                    reference_velocity=float(data["reference_velocity"]),
                )
        except (OSError, ValueError, KeyError) as exc:
            raise KeyError(key) from exc
        self._memory[key] = cal
        return cal

    def __setitem__(self, key: str, cal: Calibration) -> None:
        self._memory[key] = cal
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=self.folder, suffix=".tmp")
        except OSError:
            return  # a read-only cache costs time, never a result
        try:
            payload: dict[str, Any] = {
                "layout": LAYOUT,
                "parameter": cal.parameter,
                "grid": cal.grid,
                "index": cal.index,
                "omega2": cal.omega2,
                "mu": cal.mu,
                "fs": cal.fs,
                "duration": cal.duration,
                "alpha": cal.alpha,
                "reference_velocity": cal.reference_velocity,
            }
            payload.update({f"case_{k}": v for k, v in cal.cases.items()})
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, **payload)
            os.replace(tmp, self._path(key))
        except OSError:
            Path(tmp).unlink(missing_ok=True)

    def __delitem__(self, key: str) -> None:
        self._memory.pop(key, None)
        self._path(key).unlink(missing_ok=True)

    def __contains__(self, key: object) -> bool:
        if not isinstance(key, str):
            return False
        try:
            self[key]
        except KeyError:
            return False
        return True

    def __iter__(self) -> Iterator[str]:
        names = {p.stem for p in self.folder.glob("*.npz")} if self.folder.is_dir() else set()
        return iter(sorted(names | set(self._memory)))

    def __len__(self) -> int:
        return sum(1 for _ in self)

"""The MAVProxy module: ``module load gearmon`` inside MAVProxy watches the vehicle's landings.

MAVProxy's ``module load NAME`` imports ``MAVProxy.modules.mavproxy_NAME``, else ``NAME`` itself,
and calls its ``init(mpstate)``; :func:`gearmon.init` (the package's) hands over to :func:`init`
here, so an installed gearmon is found without a file inside MAVProxy (``docs/watch.md``).

The module feeds every message MAVProxy receives from the vehicle (``mavlink_packet``) to a
:class:`gearmon.live.monitor.LiveMonitor` and, from MAVProxy's idle loop, prints each landing once it is
assessed. At the first frame it asks for a larger receive buffer on MAVProxy's UDP links
(:func:`gearmon.telemetry.link.raise_receive_buffer`): a burst then waits instead of being dropped. Console command ``gearmon``:

* ``gearmon`` / ``gearmon status``: the airframe, its struts' last verdicts, the monitor's counts;
* ``gearmon last``: the last landing in full;
* ``gearmon aircraft NAME|PATH``: the airframe (default ``$GEARMON_AIRCRAFT``, else none: landings
  without strut assessment);
* ``gearmon jsonl PATH``: also append each landing as one JSON line (``docs/watch.md``) to PATH;
* ``gearmon silence SECONDS``: no frame for this long: analyse what waits (default ``SILENCE``);
* ``gearmon tail ID [DB]``: also store each landing in the fleet database (default
  :func:`gearmon.fleet.store.default_path`) under this tail number, as ``gearmon watch --tail``.
"""

from __future__ import annotations

import json
import math
import os
import time
from typing import Any

from MAVProxy.modules.lib import mp_module

from gearmon.core.errors import GearmonError
from gearmon.live.monitor import LandingReport, LiveMonitor
from gearmon.live.watch import SILENCE, format_landing, ingest_reports
from gearmon.sim.airframe import Airframe, load_airframe
from gearmon.telemetry.link import raise_receive_buffer

USAGE = "usage: gearmon [status | last | aircraft NAME|PATH | jsonl PATH | silence SECONDS | tail ID [DB]]"


class GearmonModule(mp_module.MPModule):
    """MAVProxy module running a :class:`gearmon.live.monitor.LiveMonitor` on the vehicle's messages.

    Parameters
    ----------
    mpstate : MAVProxy MPState
        MAVProxy's state.
    """

    def __init__(self, mpstate: Any) -> None:
        super().__init__(mpstate, "gearmon", "landing-gear damping of each landing (gearmon watch)")
        self.airframe: Airframe | None = None
        self._aircraft = ""  # the name or folder the airframe was given by (the store's aircraft type)
        self.jsonl: str | None = None
        self.tail: str | None = None
        self.db: str | None = None
        self.last_packet = 0.0
        self.silence = SILENCE
        self.silent = False
        self.monitor = LiveMonitor(source="mavproxy", cache=self._cache())
        self.add_command("gearmon", self.cmd_gearmon, "landing-gear damping: last landing, airframe status", ["<status|last>"])
        name = os.environ.get("GEARMON_AIRCRAFT")
        if name:
            self._set_airframe(name)
        print(f"gearmon: watching landings (airframe {self.airframe.name if self.airframe else 'none'})", flush=True)

    @staticmethod
    def _cache() -> Any:
        from gearmon.pipeline.cache import CalibrationCache

        return CalibrationCache()

    def _set_airframe(self, name: str) -> None:
        try:
            self.airframe = load_airframe(name)
            self._aircraft = name
        except GearmonError as exc:
            print(f"gearmon: {exc}", flush=True)
            return
        self.monitor.set_airframe(self.airframe)
        print(f"gearmon: airframe {self.airframe.name}", flush=True)

    # ---------------------------------------------------------------------------------------
    # MAVProxy hooks

    def mavlink_packet(self, m: Any) -> None:
        """Every message from the vehicle (MAVProxy passes no BAD_DATA)."""
        if not self.last_packet:  # the first frame: the links are open; let UDP ones hold bursts
            for link in getattr(self.mpstate, "mav_master", []):
                raise_receive_buffer(link)
        self.last_packet = time.monotonic()
        if self.silent:
            self.silent = False
            print("gearmon: frames flow again", flush=True)
        self.monitor.feed(m)

    def idle_task(self) -> None:
        """Report the landings assessed meanwhile; after ``silence`` without frames, analyse what waits."""
        if self.last_packet and not self.silent and time.monotonic() - self.last_packet > self.silence:
            self.silent = True
            print(f"gearmon: no frame for {self.silence:g} s: analysing what is pending", flush=True)
            self.monitor.link_lost()
        for report in self.monitor.poll():
            self._report(report)
        while self.monitor.errors:
            print(f"gearmon: {self.monitor.errors.pop(0)}", flush=True)

    def unload(self) -> None:
        """Stop the analysis worker (without waiting for a running analysis)."""
        self.monitor.finish(wait=False)

    def _report(self, report: LandingReport) -> None:
        doc = report.to_dict()
        doc["bad_packets"] = self._bad_packets()
        if self.tail and self.airframe is not None:
            from gearmon.fleet.store import open_store

            try:
                with open_store(self.db) as store:
                    (doc["ingest"],) = ingest_reports(store, [report], tail=self.tail, aircraft=self._aircraft)
            except GearmonError as exc:
                print(f"gearmon: cannot store the landing under {self.tail}: {exc}", flush=True)
        if self.jsonl:  # first the file, then the console: a reader who saw the line finds the record
            with open(self.jsonl, "a", encoding="utf-8") as fh:
                fh.write(json.dumps(doc) + "\n")
        print("gearmon: " + format_landing(report), flush=True)

    def _bad_packets(self) -> int:
        """Frames the master link's parser rejected (MAVProxy keeps BAD_DATA from the modules)."""
        try:
            return int(self.mpstate.master().mav.total_receive_errors)
        except Exception:  # no master link (yet)
            return 0

    # ---------------------------------------------------------------------------------------
    # the console command

    def cmd_gearmon(self, args: list[str]) -> None:
        """``gearmon [status | last | aircraft NAME|PATH | jsonl PATH | silence SECONDS | tail ID [DB]]``."""
        if not args or args[0] == "status":
            print(self.status_text(), flush=True)
        elif args[0] == "last":
            last = self.monitor.last_report
            print(format_landing(last) if last else "gearmon: no landing yet", flush=True)
        elif args[0] == "aircraft" and len(args) == 2:
            self._set_airframe(args[1])
        elif args[0] == "jsonl" and len(args) == 2:
            self.jsonl = args[1]
            print(f"gearmon: landings also go to {self.jsonl} (JSON lines)", flush=True)
        elif args[0] == "silence" and len(args) == 2:
            try:
                value = float(args[1])
            except ValueError:
                value = math.nan
            if not (math.isfinite(value) and value > 0):
                print(f"gearmon: silence must be a positive number of seconds, got {args[1]!r}", flush=True)
                return
            self.silence = value
            print(f"gearmon: no frame for {value:g} s counts as silence", flush=True)
        elif args[0] == "tail" and len(args) in (2, 3):
            if self.airframe is None:
                print("gearmon: the fleet store needs the airframe first: gearmon aircraft NAME|PATH", flush=True)
                return
            self.tail, self.db = args[1], args[2] if len(args) == 3 else None
            print(f"gearmon: landings are stored under {self.tail}", flush=True)
        else:
            print(USAGE, flush=True)

    def status_text(self) -> str:
        """The airframe, each strut's last verdict, the monitor's counts, the last landing."""
        s = self.monitor.status()
        rows = [
            f"gearmon: airframe {self.airframe.name if self.airframe else 'none (gearmon aircraft NAME)'}; "
            f"{s['packets']} frames, {self._bad_packets()} bad, boot {s['boot']}, buffer {s['buffer_span']:.0f} s "
            f"({s['buffer_bytes'] / 2**20:.1f} MiB), armed {s['armed']}, analyses pending {s['analyses_pending']}, "
            f"{s['landings']} landing(s)"
        ]
        last = self.monitor.last_report
        if self.airframe is not None:
            struts = {r.assessment.name: r for r in last.landing.struts} if last else {}
            for strut in self.airframe.struts:
                r = struts.get(strut.name)
                if r is None:
                    rows.append(f"  {strut.name:<11} no landing assessed yet")
                elif r.assessment.assessable:
                    a = r.assessment
                    rows.append(f"  {strut.name:<11} {r.verdict:<8} zeta2 {a.zeta2:.3f}, health {a.health:.2f} (last landing)")
                else:
                    rows.append(f"  {strut.name:<11} {r.verdict} ({r.assessment.reason})")
        rows.append(format_landing(last) if last else "  no landing yet")
        return "\n".join(rows)


def init(mpstate: Any) -> GearmonModule:
    """MAVProxy's entry point for ``module load gearmon``.

    Parameters
    ----------
    mpstate : MAVProxy MPState
        MAVProxy's state.
    """
    return GearmonModule(mpstate)

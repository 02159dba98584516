"""The rules every layer applies the same way: status thresholds and margins, the record window.

One home for them: the verdict of one landing's strut (``gearmon simulate``, ``gearmon analyze``,
``gearmon watch``) and the status of a strut's track over landings (``gearmon status``, the report)
both end in :func:`health_status`, and every layer cuts its records with the same window.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # typing only: the rules sit below the assessment they judge
    from gearmon.core.assess import StrutAssessment

#: A strut whose health is below the service threshold plus this margin is WATCHed. [-]
WATCH_MARGIN = 0.1
#: One landing's strut is OK only if its health is above the service threshold by this many
#: standard errors too (one-sided 97.7 %): an uncertain reading near the threshold is WATCHed. [-]
OK_SIGMAS = 2.0
#: Spring stiffness relative to nominal below which the strut needs servicing (its gas charge is
#: low: a 15 % loss of stiffness is about a 15 % loss of precharge pressure). [-]
SERVICE_STIFFNESS = 0.85
#: Status order, worst first (INSPECT is the airframe's, after a hard landing).
STATUS_ORDER = ("INSPECT", "SERVICE", "WATCH", "OK", "NO DATA")

#: ATA iSpec 2200 chapters of a finding: main gear, nose (and tail) gear, and the conditional
#: inspection after a hard landing (chapter 05-51, "unscheduled maintenance checks").
ATA_MAIN_GEAR = "32-10"
ATA_NOSE_GEAR = "32-20"
ATA_HARD_LANDING = "05-51"

#: Record length after each contact. [s]
DEFAULT_DURATION = 15.0
#: A simulation or a live record runs this much longer than the record so a nose gear touching
#: later still gets a full one. [s]
LATE_CONTACT_MARGIN = 10.0


def health_status(health: float, low: float, threshold: float) -> str:
    """SERVICE, WATCH or OK for a health estimate and the lower end of its interval.

    Parameters
    ----------
    health : float
        The damper's health (``a2 / a2_nominal``). [-]
    low : float
        The lower end of the health's interval (the caller's confidence). [-]
    threshold : float
        The airframe's service threshold on the health. [-]
    """
    if health < threshold:
        return "SERVICE"
    if health < threshold + WATCH_MARGIN or low < threshold:
        return "WATCH"
    return "OK"


def verdict(assessment: StrutAssessment, service_health: float, service_stiffness: float = SERVICE_STIFFNESS) -> str:
    """One landing's verdict for a strut from its identified health and stiffness (never from the paper's index).

    ``NOT ASSESSED`` (not identified), ``INSPECT`` (it bottomed out), ``SERVICE`` (health below the
    service threshold, or stiffness below ``service_stiffness``), ``WATCH`` (health within
    ``WATCH_MARGIN`` of the threshold, or not ``OK_SIGMAS`` standard errors clear of it), ``OK``;
    ``BASELINE`` for an identified strut whose airframe gives no ``damper_a2``: its health is
    relative to its own first landings, which the fleet store keeps (``gearmon status``).

    Parameters
    ----------
    assessment : StrutAssessment
        The strut's assessment.
    service_health : float
        The airframe's service threshold on ``a2 / a2_nominal``. [-]
    service_stiffness : float
        Service threshold on the stiffness ratio. [-]
    """
    a = assessment
    soft = math.isfinite(a.stiffness_ratio) and a.stiffness_ratio < service_stiffness
    if a.assessable and a.health_reference == "baseline":
        # no nominal damper: the health is the fleet store's, relative to the strut's own baseline
        if a.bottomed:
            return "INSPECT"
        return "SERVICE" if soft else "BASELINE"
    if not a.assessable or not math.isfinite(a.health):
        return "NOT ASSESSED"
    if a.bottomed:
        return "INSPECT"
    if soft:
        return "SERVICE"
    sigma = a.health_sigma if math.isfinite(a.health_sigma) else 0.0
    return health_status(a.health, a.health - OK_SIGMAS * sigma, service_health)


def ata_chapter(strut: str) -> str:
    """The ATA chapter of a strut by its name: ``32-20`` for a nose or tail gear, else ``32-10`` (main gear)."""
    low = strut.lower()
    return ATA_NOSE_GEAR if "nose" in low or "tail" in low else ATA_MAIN_GEAR


def worst(statuses: Sequence[str]) -> str:
    """The worst of some statuses (``STATUS_ORDER``); NO DATA for none."""
    return min(statuses, key=STATUS_ORDER.index, default="NO DATA")


__all__ = [
    "ATA_HARD_LANDING",
    "ATA_MAIN_GEAR",
    "ATA_NOSE_GEAR",
    "DEFAULT_DURATION",
    "LATE_CONTACT_MARGIN",
    "OK_SIGMAS",
    "SERVICE_STIFFNESS",
    "STATUS_ORDER",
    "WATCH_MARGIN",
    "ata_chapter",
    "health_status",
    "verdict",
    "worst",
]

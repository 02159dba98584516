"""Tail numbers: the one rule that turns what a user types into the airframe's identity.

``gearmon ingest --tail " n28pa"``, ``--tail N28PA`` and ``gearmon status n28pa`` name one airframe.
The rule (:func:`normalize_tail`), applied once wherever a tail enters gearmon (the command line,
:class:`gearmon.fleet.store.Store`'s methods, ``gearmon watch --tail``) and to the rows stored before
it (schema migration 5, :func:`canonical_tail`):

1. Unicode NFKC normalisation (a full-width ``Ｎ２８ＰＡ`` is ``N28PA``);
2. leading and trailing white space removed, inner runs of white space made one space;
3. upper case;
4. refused: an empty result, a control or other non-printable character (``Cc``, ``Cf``, ``Cs``,
   ``Co``, ``Cn``: a tab, a NUL, a lone surrogate from an undecodable argument), and more than
   :data:`MAX_TAIL_LENGTH` characters (ICAO registrations have at most 7; serial numbers used as
   tails of small UAVs run longer).
"""

from __future__ import annotations

import unicodedata

from gearmon.core.errors import StoreError

#: The longest tail accepted, in characters (after normalisation). [-]
MAX_TAIL_LENGTH = 32


def canonical_tail(text: str) -> str:
    """Steps 1-3 of the rule (no refusal): NFKC, trimmed, inner white space one space, upper case."""
    return " ".join(unicodedata.normalize("NFKC", text).split()).upper()


def normalize_tail(text: str) -> str:
    """The airframe identity of a typed tail number (the module's rule).

    Parameters
    ----------
    text : str
        The tail as given. [-]

    Returns
    -------
    str
        The normalised tail. [-]

    Raises
    ------
    StoreError
        Empty, longer than :data:`MAX_TAIL_LENGTH`, or holding a non-printable character.
    """
    bad = next((c for c in text if unicodedata.category(c).startswith("C") and not c.isspace()), None)
    if bad is None:
        bad = next((c for c in text if c.isspace() and c not in " \u3000\u00a0"), None)
    if bad is not None:
        raise StoreError(
            f"the tail number {text!r} holds the control character U+{ord(bad):04X}; expected letters, digits and '-'"
        )
    tail = canonical_tail(text)
    if not tail:
        raise StoreError("the tail number must not be empty (--tail ID)")
    if len(tail) > MAX_TAIL_LENGTH:
        raise StoreError(f"the tail number is {len(tail)} characters long; at most {MAX_TAIL_LENGTH} are accepted")
    return tail


__all__ = ["MAX_TAIL_LENGTH", "canonical_tail", "normalize_tail"]

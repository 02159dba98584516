"""Opening a live MAVLink link with pymavlink: the connection, its UDP receive buffer, a closed peer.

:func:`open_link` opens a pymavlink connection string (``udpin:``, ``udp:``, ``tcp:``, a serial
device) without pymavlink's own reconnecting, turns a TCP peer's close into a
:class:`gearmon.core.errors.TelemetryError` and asks for a ``RECEIVE_BUFFER`` [bytes] receive buffer
on UDP sockets (:func:`raise_receive_buffer`); :func:`reopen_link` and :func:`close_link` are the
quiet versions a watch that outlives a broken link needs. Modules here may import ``gearmon.core``
only; :mod:`gearmon.live.watch` reads the messages.
"""

from __future__ import annotations

from typing import Any

from gearmon.core.errors import TelemetryError

#: Receive buffer asked for on UDP links (Linux caps it at ``net.core.rmem_max``). [bytes]
RECEIVE_BUFFER = 4 * 2**20


def open_link(connection: str) -> Any:
    """The pymavlink connection (receive buffer of UDP sockets raised, see :func:`raise_receive_buffer`).

    Parameters
    ----------
    connection : str
        pymavlink connection string: ``udpin:HOST:PORT``, ``udp:HOST:PORT``, ``tcp:HOST:PORT``, a
        serial device (``/dev/ttyUSB0,57600``). [-]

    Raises
    ------
    TelemetryError
        If pymavlink cannot open it.
    """
    from pymavlink import mavutil

    try:
        conn = mavutil.mavlink_connection(connection, autoreconnect=False, retries=0)
    except (OSError, ValueError, OverflowError) as exc:  # OverflowError: a port outside 0-65535
        raise TelemetryError(f"cannot open the MAVLink link {connection!r}: {exc}") from exc
    if hasattr(conn, "handle_eof"):  # TCP: pymavlink prints and spins on a closed peer; make it an error
        conn.handle_eof = conn.handle_disconnect = _peer_closed
    raise_receive_buffer(conn)
    return conn


def raise_receive_buffer(conn: Any, size: int = RECEIVE_BUFFER) -> None:
    """Ask for a receive buffer of ``size`` on a pymavlink UDP connection (the system may cap it).

    A burst of frames that the receiver cannot take at once then waits in the kernel instead of
    being dropped. Other connections are left as they are.

    Parameters
    ----------
    conn : pymavlink mavfile
        The connection.
    size : int
        Buffer asked for. [bytes]
    """
    import socket

    port = getattr(conn, "port", None)
    if isinstance(port, socket.socket) and port.type == socket.SOCK_DGRAM:
        try:
            port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, size)
        except OSError:
            pass


def _peer_closed() -> None:
    raise TelemetryError("the peer closed the connection")


def reopen_link(connection: str) -> Any:
    """The connection opened again, None if it cannot be now."""
    try:
        return open_link(connection)
    except TelemetryError:
        return None


def close_link(conn: Any) -> None:
    """Close a connection; a broken one's error is ignored (closing must not end a watch)."""
    try:
        conn.close()
    except Exception:  # closing a broken link must not end the watch
        pass


__all__ = ["RECEIVE_BUFFER", "close_link", "open_link", "raise_receive_buffer", "reopen_link"]

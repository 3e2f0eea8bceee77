"""UDP receivers and senders for the SSL streams (vision, referee, tracker, simulators).

A receiver is polled, never blocks and never raises on bad input: the control loop calls
`drain()` once per cycle (or waits on `fileno()` with select) and gets every packet that
arrived since, already decoded. Packets that do not decode are counted and skipped.

Multicast works on one chosen interface. For a simulator on the same machine that is the
loopback interface, 127.0.0.1, which needs no multicast route: the group is joined on
127.0.0.1 and the sender sets IP_MULTICAST_IF to 127.0.0.1 with loopback on, which works in
an unprivileged container.
"""

from __future__ import annotations

import contextlib
import ipaddress
import logging
import socket
import sys
import time
from collections.abc import Callable
from typing import Generic, Self, TypeVar

from google.protobuf.message import DecodeError, Message

__all__ = ["UdpReceiver", "UdpSender", "is_multicast", "protobuf_decoder"]

_log = logging.getLogger(__name__)

T = TypeVar("T")
M = TypeVar("M", bound=Message)

Address = tuple[str, int]

MAX_DATAGRAM = 65535  # largest UDP payload over IPv4
# Four cameras at 60-75 Hz plus geometry bursts can outrun a slow cycle; a large kernel buffer
# keeps the packets until drain() runs (the kernel caps it at net.core.rmem_max).
DEFAULT_RECV_BUFFER = 4 * 1024 * 1024
# At most one debug line per this many seconds for undecodable packets: a flood of garbage
# must not turn into a flood of log lines inside the control loop.
DECODE_ERROR_LOG_INTERVAL_S = 1.0


def is_multicast(address: str) -> bool:
    """True for an IPv4 address in 224.0.0.0/4."""
    try:
        return ipaddress.IPv4Address(address).is_multicast
    except ValueError:
        return False  # a host name: unicast


def protobuf_decoder(message_class: type[M]) -> Callable[[bytes], M]:
    """A decoder for UdpReceiver that parses one protobuf message per datagram.

    Rejects what protobuf alone would accept: a datagram in which no field of the schema is
    set (an empty datagram, or another message type whose fields all land in the unknown
    set) and a message missing required fields (upb does not check them when parsing).
    Unknown fields next to known ones are kept: newer senders add fields.
    """
    name = message_class.DESCRIPTOR.name

    def decode(data: bytes) -> M:
        msg = message_class.FromString(data)
        if not msg.ListFields():
            raise DecodeError(f"{len(data)}-byte datagram sets no field of {name}")
        if not msg.IsInitialized():
            missing = ", ".join(msg.FindInitializationErrors()[:5])
            raise DecodeError(f"{name} missing required fields: {missing}")
        return msg

    decode.__name__ = f"decode_{name}"
    return decode


def _identity(data: bytes) -> bytes:
    return data


class UdpReceiver(Generic[T]):
    """A non-blocking UDP socket for one stream, multicast or unicast.

        with UdpReceiver(*ports.VISION, decoder=protobuf_decoder(SSL_WrapperPacket)) as rx:
            for packet, sender, recv_time in rx.drain():
                ...

    - `address` in 224.0.0.0/4: join that group on `interface` (an IPv4 address of a local
      interface; "0.0.0.0" lets the kernel choose) and bind the port with SO_REUSEADDR (and
      SO_REUSEPORT), so several receivers, in this or other processes, share the group.
    - otherwise: bind (address, port) for unicast; `interface` is not used. Port 0 picks a
      free port (see `port`).

    `decoder` turns each datagram into T (default: the bytes as they came). A datagram it
    raises on is counted in `decode_errors` and skipped. `clock` stamps each packet on
    receipt (default time.time, Unix seconds, the clock ssl-vision's t_capture uses).
    """

    def __init__(
        self,
        address: str,
        port: int,
        interface: str = "127.0.0.1",
        decoder: Callable[[bytes], T] | None = None,
        *,
        clock: Callable[[], float] = time.time,
        recv_buffer: int = DEFAULT_RECV_BUFFER,
    ) -> None:
        self.address = address
        self.interface = interface
        self.multicast = is_multicast(address)
        self._decode: Callable[[bytes], T] = decoder or _identity  # type: ignore[assignment]
        self._clock = clock
        self.decode_errors = 0  # datagrams the decoder rejected
        self.received = 0  # datagrams received, good or bad
        self._last_error_log = -float("inf")
        self._errors_since_log = 0
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        try:
            self._setup(port, recv_buffer)
        except OSError:
            self._sock.close()
            raise

    def _setup(self, port: int, recv_buffer: int) -> None:
        sock = self._sock
        with contextlib.suppress(OSError):  # a smaller buffer still works
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, recv_buffer)
        if not self.multicast:
            sock.bind((self.address, port))
            sock.setblocking(False)
            return
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        if hasattr(socket, "SO_REUSEPORT"):
            # some kernels define it but refuse it; SO_REUSEADDR suffices there
            with contextlib.suppress(OSError):
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
        # Binding to the group (not 0.0.0.0) keeps out other groups' traffic on the same
        # port, e.g. a referee on 224.5.23.1 when we want vision on 224.5.23.2. Windows
        # cannot bind a multicast address.
        sock.bind(("" if sys.platform == "win32" else self.address, port))
        mreq = socket.inet_aton(self.address) + socket.inet_aton(self.interface)
        try:
            sock.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, mreq)
        except OSError as e:
            raise OSError(
                e.errno,
                f"cannot join multicast group {self.address} on interface {self.interface}: "
                f"{e.strerror} (is {self.interface} the address of a local interface?)",
            ) from e
        sock.setblocking(False)

    @property
    def port(self) -> int:
        """The local port (the one the kernel chose when constructed with port 0)."""
        return self._sock.getsockname()[1]

    def fileno(self) -> int:
        """For select/poll/selectors."""
        return self._sock.fileno()

    def drain(self, max_packets: int | None = None) -> list[tuple[T, Address, float]]:
        """Every packet waiting now (at most max_packets), as (decoded, sender, recv_time).

        Never blocks and never raises for bad packets.
        """
        out: list[tuple[T, Address, float]] = []
        recvfrom = self._sock.recvfrom
        decode = self._decode
        clock = self._clock
        while max_packets is None or len(out) < max_packets:
            try:
                data, sender = recvfrom(MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                break  # nothing more pending
            except ConnectionRefusedError:
                continue  # an ICMP error for an earlier send on this socket; not a packet
            recv_time = clock()
            self.received += 1
            try:
                value = decode(data)
            except Exception as e:  # any decoder failure means a bad packet, never a crash
                self._decode_failed(data, sender, e)
                continue
            out.append((value, sender, recv_time))
        return out

    def _decode_failed(self, data: bytes, sender: Address, error: Exception) -> None:
        self.decode_errors += 1
        self._errors_since_log += 1
        now = time.monotonic()
        if now - self._last_error_log >= DECODE_ERROR_LOG_INTERVAL_S:
            _log.debug(
                "%s:%d: skipped %d undecodable packet(s); latest %d bytes from %s:%d: %s",
                self.address,
                self.port,
                self._errors_since_log,
                len(data),
                sender[0],
                sender[1],
                error,
            )
            self._last_error_log = now
            self._errors_since_log = 0

    def close(self) -> None:
        self._sock.close()

    @property
    def closed(self) -> bool:
        return self._sock.fileno() < 0

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        kind = "multicast" if self.multicast else "unicast"
        return f"UdpReceiver({self.address!r}, {self.port}, {kind}, interface={self.interface!r})"


class UdpSender:
    """Sends datagrams to one address, multicast or unicast.

    For a multicast group the datagrams leave by `interface` (IP_MULTICAST_IF), with the
    given TTL (1: stay on the local network) and loopback on, so receivers on this host get
    them too. The socket is bound to an ephemeral port (`port`), which is where a simulator
    sends its replies.
    """

    def __init__(self, address: str, port: int, interface: str = "127.0.0.1", ttl: int = 1) -> None:
        self.address = address
        self.destination: Address = (address, port)
        self.interface = interface
        self.multicast = is_multicast(address)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        try:
            if self.multicast:
                ip = socket.IPPROTO_IP
                self._sock.setsockopt(ip, socket.IP_MULTICAST_IF, socket.inet_aton(interface))
                self._sock.setsockopt(ip, socket.IP_MULTICAST_TTL, ttl)
                self._sock.setsockopt(ip, socket.IP_MULTICAST_LOOP, 1)
            self._sock.bind(("", 0))
        except OSError:
            self._sock.close()
            raise

    @property
    def port(self) -> int:
        """The local (source) port."""
        return self._sock.getsockname()[1]

    def fileno(self) -> int:
        return self._sock.fileno()

    def send(self, message: Message | bytes) -> int:
        """Send one datagram (a protobuf message is serialized); return the bytes sent.

        Raises OSError when the kernel refuses (no route, datagram too large).
        """
        if isinstance(message, bytes | bytearray | memoryview):
            data = bytes(message)
        else:
            data = message.SerializeToString()
        return self._sock.sendto(data, self.destination)

    def close(self) -> None:
        self._sock.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"UdpSender({self.address!r}, {self.destination[1]}, interface={self.interface!r})"

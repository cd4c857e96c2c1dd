"""``HOST:PORT`` addresses of the live UDP stream (IPv4, or ``[IPv6]:PORT``)."""

from __future__ import annotations

import ipaddress
import socket

from teleoplog.errors import ConfigError

LOOPBACK = "127.0.0.1"


def parse_address(text: str, *, allow_any_port: bool = False) -> tuple[str, int]:
    """``"127.0.0.1:9870"`` -> ``("127.0.0.1", 9870)``; a bare ``PORT`` means loopback.

    Port 0 (let the system choose a free port) only when ``allow_any_port``.
    """
    text = text.strip()
    host, sep, port_text = text.rpartition(":")
    if not sep:
        host, port_text = LOOPBACK, text
    host = host.strip("[]") or LOOPBACK
    try:
        port = int(port_text)
    except ValueError:
        raise ConfigError(f"address {text!r}: expected HOST:PORT with a numeric port") from None
    low = 0 if allow_any_port else 1
    if not low <= port <= 65535:
        raise ConfigError(f"address {text!r}: port must be in [{low}, 65535]")
    if host != "localhost":
        try:
            ipaddress.ip_address(host)
        except ValueError:
            raise ConfigError(f"address {text!r}: {host!r} is not an IP address") from None
    else:
        host = LOOPBACK
    return host, port


def udp_socket(host: str) -> socket.socket:
    """A UDP socket of the family of ``host``."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    return socket.socket(family, socket.SOCK_DGRAM)


def is_loopback(host: str) -> bool:
    """True for 127.0.0.0/8 and ::1."""
    return ipaddress.ip_address(host).is_loopback


def check_destination(host: str, *, allow_remote: bool = False) -> None:
    """Refuse (ConfigError) a destination a stream may not be sent to, before any socket.

    A teleoperation stream moves whatever robot listens to it: loopback (127.0.0.0/8,
    ::1) is always allowed; another unicast host only with ``allow_remote`` (the CLI's
    ``--allow-remote``, the switch that can move a real robot); multicast, broadcast and
    the unspecified address (every robot of a network, or none in particular) never.
    """
    address = ipaddress.ip_address(host)
    if isinstance(address, ipaddress.IPv6Address) and address.ipv4_mapped is not None:
        address = address.ipv4_mapped  # ::ffff:224.0.0.1 is 224.0.0.1
    if address.is_loopback:
        return
    if address.is_multicast:
        raise ConfigError(f"refusing to stream to {host}: a multicast address reaches every "
                          f"listener of the group (stream to one host)")
    if address == ipaddress.IPv4Address("255.255.255.255"):
        raise ConfigError(f"refusing to stream to {host}: a broadcast address reaches every "
                          f"host of the network (stream to one host)")
    if address.is_unspecified:
        raise ConfigError(f"refusing to stream to {host}: not a destination (give a host)")
    if not allow_remote:
        raise ConfigError(f"refusing to stream to {host}: not loopback; a stream sent to a "
                          f"real robot moves it: add --allow-remote if that is what you want")

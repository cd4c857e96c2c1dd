"""Kernel receive time stamps of UDP datagrams (Linux SO_TIMESTAMPNS), else user space.

A stamp taken in Python after ``recvfrom`` returns includes however long the datagram
waited in the socket buffer while the recorder was busy (writing a chunk, an fsync, the
first message's schema registration): tens of milliseconds at worst, all of it added to
the measured tau_f (S8). The kernel stamps each datagram as it arrives instead, on the
same CLOCK_REALTIME as ``time.time_ns()``. Python does not export the option's number;
it is 35 on the Linux architectures that use the generic socket constants, listed below.
Elsewhere (or if the option is refused) the stamp is ``time.time_ns()`` after the read.
When no socket of the machine had the option on, Linux turns stamping on a moment after it
is set (a deferred work item): a datagram arriving in that moment is stamped when read.
"""

from __future__ import annotations

import platform
import socket
import struct
import sys
import time

SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35)
_GENERIC_SOCKET_ARCHES = {"x86_64", "amd64", "aarch64", "arm64", "i386", "i686", "riscv64"}
_TIMESPEC = {16: struct.Struct("=qq"), 8: struct.Struct("=ii")}


class DatagramReader:
    """``read(buffer) -> (size, receive_ns, sender)``: one datagram into ``buffer`` with its
    stamp and the sender's address."""

    def __init__(self, sock: socket.socket) -> None:
        self._sock = sock
        self.kernel_stamps = False
        if sys.platform == "linux" and platform.machine().lower() in _GENERIC_SOCKET_ARCHES:
            try:
                sock.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
                self.kernel_stamps = True
            except OSError:
                self.kernel_stamps = False

    def read(self, buffer: bytearray) -> tuple[int, int, tuple]:
        """Block (up to the socket's timeout) for one datagram; truncates to ``len(buffer)``."""
        if not self.kernel_stamps:
            size, sender = self._sock.recvfrom_into(buffer)
            return size, time.time_ns(), sender
        size, ancillary, _flags, sender = self._sock.recvmsg_into([buffer], 64)
        fallback = time.time_ns()
        for level, kind, data in ancillary:
            if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS and len(data) in _TIMESPEC:
                seconds, nanoseconds = _TIMESPEC[len(data)].unpack(data)
                return size, seconds * 1_000_000_000 + nanoseconds, sender
        return size, fallback, sender

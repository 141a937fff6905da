"""Exceptions of the hardware layer; each names the fault so the env can decide what to do."""

from __future__ import annotations


class HardwareError(Exception):
    """Base class of every fault on the serial link or the board."""


class LinkLostError(HardwareError):
    """The port vanished or cannot be opened (unplugged cable, emulator gone, USB reset)."""


class ResponseTimeoutError(HardwareError):
    """The board did not answer a query completely within the read timeout."""


class GarbageReplyError(HardwareError):
    """The board answered bytes that cannot be a reply to the query (noise, wrong baud rate)."""


class PersistentBoardError(HardwareError):
    """The board's error flags came back on every check, across a reset: a setting disagrees
    (CRC, device number, baud rate, ...). Not retried: learning stops with the likely cause."""

"""The legacy PS/2 mouse packet stream (3 bytes per packet, "standard" / stream mode).

Byte 0: bit 7 Y overflow, 6 X overflow, 5 Y sign, 4 X sign, 3 always 1, 2 middle, 1 right,
0 left button. Bytes 1 and 2: the low 8 bits of the X and Y movement, which with the sign bits
are 9-bit two's complement (-256..255). +X is right, +Y is *up* (away from the user), unlike
screen coordinates. Packets with an overflow bit carry no trustworthy motion and are dropped.

A decoder that starts mid-stream or loses a byte must find the next packet start. Bit 3 alone
(always set in byte 0) is a weak mark: half of all data bytes have it, and a periodic stream can
stay misaligned for good, decoding bogus motion. The robot's mouse is dragged, never clicked, and
reports at its sample rate (40-200 Hz), so one packet moves far less than 128 counts: the
``strict`` decoder (the default) accepts a byte as a packet start only if it has bit 3 set, no
button and no overflow bit, and sign bits that agree with the top bits of both data bytes (a
delta in -128..127). A random byte passes about one time in 250; anything else is skipped one
byte at a time (counted in ``resyncs``). :func:`encode_motion` emits such packets, as a mouse does.
"""

from __future__ import annotations

ALWAYS_ONE = 0x08
X_SIGN, Y_SIGN, X_OVERFLOW, Y_OVERFLOW = 0x10, 0x20, 0x40, 0x80
MAX_DELTA, MIN_DELTA = 255, -256
#: The most one packet of a mouse sampling at its rate moves (strict decoding accepts no more).
MAX_PACKET_DELTA, MIN_PACKET_DELTA = 127, -128
BUTTONS = 0x07


def encode_packet(dx: int, dy: int, buttons: int = 0) -> bytes:
    """One packet for a movement of ``dx``, ``dy`` counts in -256..255 (``buttons`` bits 0-2)."""
    if not (MIN_DELTA <= dx <= MAX_DELTA and MIN_DELTA <= dy <= MAX_DELTA):
        raise ValueError(f"a PS/2 packet carries -256..255 per axis, got ({dx}, {dy}); use encode_motion")
    head = ALWAYS_ONE | (buttons & 0x07) | (X_SIGN if dx < 0 else 0) | (Y_SIGN if dy < 0 else 0)
    return bytes([head, dx & 0xFF, dy & 0xFF])


def encode_motion(dx: int, dy: int) -> bytes:
    """As many packets of at most 127 counts as a movement needs (a real mouse reports at its
    sample rate, so a large movement spreads over many small packets)."""
    out = bytearray()
    while True:
        step_x = min(max(dx, MIN_PACKET_DELTA), MAX_PACKET_DELTA)
        step_y = min(max(dy, MIN_PACKET_DELTA), MAX_PACKET_DELTA)
        if out and step_x == 0 and step_y == 0:
            return bytes(out)
        out += encode_packet(step_x, step_y)
        dx, dy = dx - step_x, dy - step_y


def _sign_agrees(head: int, sign_bit: int, data: int) -> bool:
    return bool(head & sign_bit) == bool(data & 0x80)


def plausible_start(head: int, x: int, y: int) -> bool:
    """``head, x, y`` can be a packet of the dragged mouse (strict decoding, module docstring)."""
    return (bool(head & ALWAYS_ONE) and not head & (BUTTONS | X_OVERFLOW | Y_OVERFLOW)
            and _sign_agrees(head, X_SIGN, x) and _sign_agrees(head, Y_SIGN, y))


class PacketDecoder:
    """Stateful stream decoder: feed any chunking of bytes, get the summed movement back.

    :param strict: find packet starts as the module docstring says (False: bit 3 only, any
        buttons, the full -256..255 range, for a mouse that is clicked or moves fast)

    ``resyncs`` counts bytes skipped to find a packet start, ``overflows`` dropped packets.
    """

    def __init__(self, strict: bool = True) -> None:
        self._pending = bytearray()
        self.strict = strict
        self.resyncs = 0
        self.overflows = 0

    def feed(self, data: bytes) -> tuple[int, int]:
        """Consume ``data``; return the ``(dx, dy)`` of every complete packet in it (+Y up)."""
        self._pending += data
        dx = dy = 0
        while len(self._pending) >= 3:
            head, x, y = self._pending[0], self._pending[1], self._pending[2]
            if not head & ALWAYS_ONE or (self.strict and not plausible_start(head, x, y)):
                del self._pending[0]
                self.resyncs += 1
                continue
            del self._pending[:3]
            if head & (X_OVERFLOW | Y_OVERFLOW):
                self.overflows += 1
                continue
            dx += x - 256 if head & X_SIGN else x
            dy += y - 256 if head & Y_SIGN else y
        return dx, dy

    def reset(self) -> None:
        """Forget a partial packet (after a reconnect, the stream restarts mid-packet)."""
        self._pending.clear()

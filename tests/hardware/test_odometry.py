"""Mouse odometry: PS/2 packets, evdev events, board counters, mounting."""

import sys
from types import SimpleNamespace

import pytest
import serial
from hypothesis import given, settings
from hypothesis import strategies as st

from sb3_traces.hardware import ps2
from sb3_traces.hardware.errors import LinkLostError
from sb3_traces.hardware.odometry import (
    EV_REL, REL_X, REL_Y, BoardCounterMouse, EvdevMouse, PS2StreamMouse, find_mice, mounted)


def test_packet_layout_known_bytes():
    # +X right 5, +Y up 3, no buttons: 0x08 (always-one bit), 5, 3.
    assert ps2.encode_packet(5, 3) == bytes([0x08, 0x05, 0x03])
    # negative X: X sign bit 0x10, two's complement low byte.
    assert ps2.encode_packet(-1, 0) == bytes([0x18, 0xFF, 0x00])
    assert ps2.encode_packet(0, -256) == bytes([0x28, 0x00, 0x00])
    assert ps2.PacketDecoder().feed(bytes([0x38, 0xFE, 0x80])) == (-2, -128)


@settings(max_examples=100, deadline=None)
@given(moves=st.lists(st.tuples(st.integers(-2000, 2000), st.integers(-2000, 2000)), max_size=10),
       cuts=st.lists(st.integers(0, 200), max_size=10))
def test_any_chunking_decodes_the_same_total(moves, cuts):
    stream = b"".join(ps2.encode_motion(dx, dy) for dx, dy in moves)
    decoder = ps2.PacketDecoder()
    total_x = total_y = 0
    start = 0
    for cut in sorted(cuts) + [len(stream)]:
        dx, dy = decoder.feed(stream[start:max(cut, start)])
        total_x, total_y = total_x + dx, total_y + dy
        start = max(cut, start)
    assert (total_x, total_y) == (sum(m[0] for m in moves), sum(m[1] for m in moves))


def test_resync_after_a_lost_byte_and_overflow_dropped():
    decoder = ps2.PacketDecoder()
    stream = ps2.encode_packet(4, 4)[1:] + ps2.encode_packet(7, -2)  # starts mid-packet
    assert decoder.feed(stream) == (7, -2)
    assert decoder.resyncs == 2
    legacy = ps2.PacketDecoder(strict=False)  # bit 3 marks a packet start; an overflow packet is dropped whole
    assert legacy.feed(bytes([0x08 | ps2.X_OVERFLOW, 0x10, 0x10])) == (0, 0)
    assert legacy.overflows == 1


class FakePort:
    def __init__(self, data=b""):
        self.data, self.dead = bytearray(data), False

    @property
    def in_waiting(self):
        if self.dead:
            raise serial.SerialException("device disconnected")
        return len(self.data)

    def read(self, n):
        out, self.data = bytes(self.data[:n]), self.data[n:]
        return out


def test_ps2_stream_mouse_reads_forward_and_lateral_and_discards_stale():
    port = FakePort(ps2.encode_packet(50, 50))  # stale: before the episode
    mouse = PS2StreamMouse(port)
    port.data += ps2.encode_packet(3, 10)[:2]
    assert mouse.read() == (0, 0)  # half a packet: nothing yet
    port.data += ps2.encode_packet(3, 10)[2:]
    assert mouse.read() == (10, 3)  # (forward = +Y, lateral = +X)
    port.dead = True
    with pytest.raises(LinkLostError):
        mouse.read()


class FakeEvdev:
    def __init__(self):
        self.events = []

    def read(self):
        if not self.events:
            raise BlockingIOError
        out, self.events = self.events, []
        return out


def test_evdev_mouse_sums_relative_events_screen_y_is_backward():
    device = FakeEvdev()
    mouse = EvdevMouse(device)
    ev = lambda t, c, v: SimpleNamespace(type=t, code=c, value=v)
    device.events = [ev(EV_REL, REL_X, 2), ev(EV_REL, REL_Y, -5), ev(0, 0, 0), ev(EV_REL, REL_X, 1), ev(EV_REL, 8, 1)]
    assert mouse.read() == (5, 3)
    assert mouse.read() == (0, 0)  # BlockingIOError: nothing pending


def test_evdev_path_without_the_package_names_the_extra():
    try:
        import evdev  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match=r"sb3-traces\[evdev\]"):
            EvdevMouse("/dev/input/event0")
    else:
        pytest.skip("python-evdev is installed")


def test_board_counters_unwrap_14_bit_rollover():
    values = {22: 16380, 23: 5}
    board = SimpleNamespace(get_position=lambda c: values[c])
    mouse = BoardCounterMouse(board, 22, 23)
    values.update({22: 6, 23: 16383})
    assert mouse.read() == (10, -6)


@pytest.mark.parametrize("forward, expected", [("+y", (4, 1)), ("-y", (-4, -1)), ("+x", (1, -4)), ("-x", (-1, 4))])
def test_mounting(forward, expected):
    source = SimpleNamespace(read=lambda: (4, 1), discard=lambda: None)
    assert mounted(source, forward).read() == expected


def test_mounting_rejects_unknown_axis():
    with pytest.raises(ValueError, match="forward must be one of"):
        mounted(None, "up")


def test_find_mice_without_evdev_names_the_extra_instead_of_returning_none(monkeypatch):
    monkeypatch.setitem(sys.modules, "evdev", None)  # import evdev raises ImportError
    with pytest.raises(ImportError, match=r"pip install 'sb3-traces\[evdev\]'"):
        find_mice()

"""``rgb_array`` frames for the study's puddle-world and random walk (mountain-car reuses gymnasium's).

SB3 makes an env from its id with ``render_mode="rgb_array"``, so every study env supports that
mode. Frames are plain numpy drawings (no display, no extra dependency)::

    puddle_world_background(penalty, is_goal, size) -> uint8 (size, size, 3)   # shading + goal, drawn once
    puddle_world_frame(background, x, y) -> uint8 frame       # adds the agent
    random_walk_frame(state, n_states, cell) -> uint8 (cell, (n_states + 2) cell, 3)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

WHITE = np.array([255, 255, 255], dtype=np.uint8)
AGENT = np.array([220, 30, 30], dtype=np.uint8)
GOAL = np.array([60, 170, 60], dtype=np.uint8)
TERMINAL = np.array([90, 90, 90], dtype=np.uint8)
EMPTY = np.array([225, 225, 225], dtype=np.uint8)
PUDDLE = np.array([30, 60, 200], dtype=np.uint8)
PUDDLE_SHADE_AT = 80.0  # penalty at which the shading is darkest (on both axes at once)


def puddle_world_background(puddle_penalty: Callable[[float, float], float], is_goal: Callable[[float, float], bool],
                            size: int = 200) -> np.ndarray:
    """The unit square (y up) with puddles shaded blue by ``puddle_penalty(x, y)`` and the region where
    ``is_goal(x, y)`` green (the env passes its own two functions)."""
    centres = (np.arange(size) + 0.5) / size
    frame = np.empty((size, size, 3), dtype=np.uint8)
    for row in range(size):
        y = 1.0 - centres[row]
        depth = np.array([min(puddle_penalty(x, y) / PUDDLE_SHADE_AT, 1.0) for x in centres])[:, None]
        frame[row] = (WHITE * (1.0 - depth) + PUDDLE * depth).astype(np.uint8)
        frame[row, [is_goal(x, y) for x in centres]] = GOAL
    return frame


def puddle_world_frame(background: np.ndarray, x: float, y: float, radius: int = 3) -> np.ndarray:
    """A copy of ``background`` with the agent at ``(x, y)`` as a red square."""
    frame = background.copy()
    size = frame.shape[0]
    col = min(int(x * size), size - 1)
    row = min(int((1.0 - y) * size), size - 1)
    frame[max(row - radius, 0) : row + radius + 1, max(col - radius, 0) : col + radius + 1] = AGENT
    return frame


def random_walk_frame(state: int, n_states: int, cell: int = 16) -> np.ndarray:
    """The chain as a strip of cells: terminals dark, the current state red."""
    colours = np.tile(EMPTY, (n_states + 2, 1))
    colours[[0, n_states + 1]] = TERMINAL
    colours[state] = AGENT
    strip = np.repeat(colours[np.newaxis, :, :], cell, axis=1)  # (1, (n+2) cell, 3)
    frame = np.repeat(strip, cell, axis=0)
    frame[:, ::cell] = 0  # cell borders
    return frame

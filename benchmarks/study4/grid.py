"""The sweep grid of the study, per scale: algorithm x domain x step size x lambda x seed.

Step sizes form a log-uniform grid from 0.01 to 1 (2 points a decade at the quick scale, 4 at the paper scale); SARSA(lambda) runs at every
lambda of the scale with replacing traces (and, at the paper scale, also with accumulating traces at
lambda = 0.9, a supplement), C-Trace has no lambda. Every run key carries its budget of episodes, so runs
of different scales never share an id in a results file.
"""

from __future__ import annotations

from dataclasses import dataclass

from benchmarks.study4.domains import DOMAINS
from sb3_traces.sweep import make_grid


@dataclass(frozen=True)
class Scale:
    """One scale of the study.

    :param name: ``"quick"`` or ``"paper"`` (the key of each domain's ``episodes``)
    :param step_sizes: the step-size grid (alpha for SARSA(lambda), beta for C-Trace)
    :param lambdas: SARSA(lambda)'s lambda values
    :param seeds: seeds of every cell
    :param accumulating_lambdas: lambdas at which SARSA(lambda) also runs with accumulating traces
        (a supplement: the tuned SARSA(lambda) is chosen among the replacing-trace runs)
    """

    name: str
    step_sizes: tuple[float, ...]
    lambdas: tuple[float, ...]
    seeds: tuple[int, ...]
    accumulating_lambdas: tuple[float, ...] = ()


def log_grid(points_per_decade: int, low_exponent: int = -2) -> tuple[float, ...]:
    """Step sizes ``10^(k / points_per_decade)`` from ``10^low_exponent`` to 1, rounded to 4 digits."""
    n = -low_exponent * points_per_decade
    return tuple(round(10.0 ** (k / points_per_decade), 4) for k in range(-n, 1))


SCALES = {
    "quick": Scale("quick", log_grid(2), (0.0, 0.9), tuple(range(3))),
    "paper": Scale("paper", log_grid(4), (0.0, 0.5, 0.8, 0.9, 0.95), tuple(range(30)), accumulating_lambdas=(0.9,)),
}
#: the paper scale's former name (results made with ``--scale full`` are the paper scale's)
ALIASES = {"full": "paper"}


def get_scale(name: str) -> Scale:
    """The scale called ``name`` (or its former name), or a ValueError listing the scales."""
    name = ALIASES.get(name, name)
    if name not in SCALES:
        raise ValueError(f"unknown scale {name!r}; use one of {sorted(SCALES)}")
    return SCALES[name]


def study_grid(scale: Scale, domains: tuple[str, ...] = tuple(DOMAINS)) -> list[dict]:
    """Every run key of the study at ``scale`` (C-Trace first, then SARSA(lambda))."""
    keys = []
    for name in domains:
        episodes = DOMAINS[name].episodes[scale.name]
        ctrace = [{"step_size": a, "episodes": episodes} for a in scale.step_sizes]
        sarsa = [{"step_size": a, "lambda": lam, "episodes": episodes} for lam in scale.lambdas for a in scale.step_sizes]
        keys += make_grid(["ctrace"], [name], scale.seeds, ctrace)
        keys += make_grid(["sarsa_lambda"], [name], scale.seeds, sarsa)
        accumulating = [
            {"step_size": a, "lambda": lam, "episodes": episodes, "trace": "accumulating"}
            for lam in scale.accumulating_lambdas for a in scale.step_sizes
        ]
        if accumulating:
            keys += make_grid(["sarsa_lambda"], [name], scale.seeds, accumulating)
    return keys

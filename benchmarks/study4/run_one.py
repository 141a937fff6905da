"""One run of the study: a learner with one step size (and lambda) on one domain for the domain's
budget of episodes, in the compiled episode loop; and the sweep's run function around it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from benchmarks.study4.domains import DOMAINS, GAMMA, Domain
from benchmarks.study4.episodic_loop import episodic_loop
from sb3_traces import CTrace
from sb3_traces.runner import make_learner
from sb3_traces.sarsa_lambda import SarsaLambda

#: the study's algorithms by run-key name
ALGORITHMS = {"ctrace": CTrace, "sarsa_lambda": SarsaLambda}
#: SARSA(lambda)'s trace kind in the study: replacing traces, as Sutton (1996) used on puddle-world
#: and mountain-car (accumulating traces are known to diverge there at large step sizes)
SARSA_TRACE = "replacing"
#: blocks of episodes the stored learning curve is averaged over
CURVE_BLOCKS = 10


@dataclass
class StudyRun:
    """The per-episode record of one run.

    :param returns: return of each episode
    :param lengths: steps of each episode
    :param errors: RMS error after each episode (the chain; empty otherwise)
    :param table: the learnt table
    :param updates: table entries updated
    """

    returns: np.ndarray
    lengths: np.ndarray
    errors: np.ndarray
    table: np.ndarray
    updates: int

    def scores(self, domain: Domain) -> np.ndarray:
        """The per-episode score of the domain (return, length or RMS error)."""
        return {"return": self.returns, "length": self.lengths.astype(float), "rms_error": self.errors}[domain.score]


def algorithm_kwargs(algorithm: str, settings: dict[str, Any]) -> dict[str, Any]:
    """Constructor arguments beyond step size and exploration: SARSA's lambda and trace kind."""
    if algorithm == "sarsa_lambda":
        return {"lambda_": float(settings["lambda"]), "trace": settings.get("trace", SARSA_TRACE)}
    if algorithm == "ctrace":
        return {}
    raise ValueError(f"unknown study algorithm {algorithm!r}; the study runs {sorted(ALGORITHMS)}")


def run_episodes(algorithm: str, domain: Domain, seed: int, step_size: float, episodes: int, **kwargs: Any) -> StudyRun:
    """Learn ``episodes`` episodes of ``domain`` with ``algorithm`` (a key of ``ALGORITHMS``).

    The model is built as a user would (``Algo(gym.make(env_id), seed=seed, learning_rate=...,
    gamma=GAMMA, **domain.exploration, **kwargs)``); the env draws come from
    ``default_rng(seed)``, as gymnasium's ``reset(seed=seed)`` makes them.
    """
    if algorithm not in ALGORITHMS:
        raise ValueError(f"unknown study algorithm {algorithm!r}; the study runs {sorted(ALGORITHMS)}")
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    setup = make_learner(
        ALGORITHMS[algorithm], domain.env_id, seed, learning_rate=float(step_size), gamma=GAMMA,
        **domain.exploration, **kwargs,
    )
    loop = episodic_loop(domain.reset, domain.step, setup.step_function, setup.act_function)
    returns = np.zeros(episodes)
    lengths = np.zeros(episodes, dtype=np.int64)
    reference = domain.reference()
    errors = np.zeros(episodes if reference.size else 0)
    updates = loop(
        setup.table, setup.learner_state, np.zeros(domain.state_size), domain.make_params(),
        int(setup.mode), setup.temperature, setup.epsilon, setup.beta, setup.gamma, domain.max_episode_steps,
        setup.learner_rng, np.random.default_rng(seed), reference, returns, lengths, errors,
    )
    return StudyRun(returns, lengths, errors, setup.table.copy(), int(updates))


def block_means(values: np.ndarray, blocks: int = CURVE_BLOCKS) -> list[float]:
    """Means of ``values`` over ``blocks`` consecutive, nearly equal blocks (fewer if too short)."""
    return [float(chunk.mean()) for chunk in np.array_split(values, min(blocks, len(values)))]


def run_one(key: dict[str, Any]) -> dict[str, Any]:
    """The sweep's run function: ``{"algorithm", "domain", "settings": {"step_size", "episodes",
    ["lambda"]}, "seed"}`` -> the score over the budget and a coarse learning curve."""
    settings = key["settings"]
    domain = DOMAINS[key["domain"]]
    run = run_episodes(
        key["algorithm"], domain, int(key["seed"]), settings["step_size"], int(settings["episodes"]),
        **algorithm_kwargs(key["algorithm"], settings),
    )
    scores = run.scores(domain)
    finite = bool(np.isfinite(run.table).all())
    return {
        "score": float(scores.mean()) if np.isfinite(scores).all() else None,
        "curve": block_means(scores) if np.isfinite(scores).all() else None,
        "steps": int(run.lengths.sum()),
        "diverged": not finite,
    }

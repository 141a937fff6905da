"""What to run on each environment of this package, in one place: the run length, what to evaluate,
the callback that shows the domain's learning curve, and the settings to pass beyond the classes'
defaults. ``sb3-traces train``, the rl-zoo3 hyper-parameters (:mod:`sb3_traces.zoo.hyperparams`)
and the README's environment table all read it.

The Q-table learners' defaults are scale-free (``temperature="auto"``, ``q_init="optimistic"``)
and take the discount an env declares (the hexapod's 0.9), so no env needs a learner setting of
its own here: ``hyperparams`` stays empty unless a measurement says otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from sb3_traces.envs.registration import NAMESPACE


@dataclass(frozen=True)
class Recommendation:
    """What to run on one env.

    :param n_timesteps: a run long enough to see learning with the defaults
    :param reward: the env's reward, in words
    :param evaluate: what to measure a policy by (``evaluate_policy``'s mean return, or another
        quantity where the return says little)
    :param domain_callback: the :mod:`sb3_traces.callbacks` class that logs the domain's own
        learning curve to TensorBoard, or None
    :param hyperparams: settings beyond the classes' defaults, for every tabular learner
    """

    n_timesteps: int
    reward: str
    evaluate: str
    domain_callback: str | None = None
    hyperparams: dict[str, Any] = field(default_factory=dict)


RECOMMENDED: dict[str, Recommendation] = {
    "NoisyCartPoleBoxes-v0": Recommendation(
        200_000, "-1 at failure, 0 otherwise (reward_mode='survival': +1 per step)",
        "episode length: steps balanced (a trial ends at failure or at 10,000 steps, the paper's criterion); "
        "evaluate_policy's return is -1 for every failing policy", "TrialLengthCallback"),
    "NoisyCartPole-v0": Recommendation(
        200_000, "+1 per step with reward_mode='survival' (default: -1 at failure, 0 otherwise)",
        "episode length, as above (Box observation: SB3's DQN/PPO, or DiscretizeObservation for a table)",
        "TrialLengthCallback"),
    "NonMarkov-v0": Recommendation(
        20_000, "the payoff at a trial's end: +1, 0, -0.1 or -2 (it depends on the previous state)",
        "payoff per trial (the mean return; 1.0 is optimal, random -0.275)", "PayoffPerTrialCallback"),
    "Hexapod-v0": Recommendation(
        20_000, "forward minus lateral mouse counts (mickeys) of the step",
        "forward mickeys per 100 steps (info['forward_mickeys']); the hand-crafted gait makes about 7,400",
        "MickeysCallback"),
    "HexapodContinuous-v0": Recommendation(
        20_000, "as Hexapod-v0", "as Hexapod-v0 (Box observation: for SB3's DQN/PPO)", "MickeysCallback"),
    "HexapodPhysics-v0": Recommendation(
        5_000, "as Hexapod-v0, on the MuJoCo robot",
        "as Hexapod-v0; the hand-crafted gait makes about 15,600 (5,000 steps: the paper's half hour, ~16 s of CPU)",
        "MickeysCallback"),
    "HexapodPhysicsContinuous-v0": Recommendation(
        5_000, "as Hexapod-v0, on the MuJoCo robot",
        "as HexapodPhysics-v0 (Box(33) proprioception: for SB3's DQN/PPO)", "MickeysCallback"),
    "HexapodSerial-v0": Recommendation(
        5_000, "as Hexapod-v0, from the robot's own mouse",
        "as Hexapod-v0 (5,000 steps: the paper's half hour on the robot)", "MickeysCallback"),
    "PuddleWorldGrid-v0": Recommendation(
        50_000, "-1 per step, minus the puddle penalty", "the return (minus the steps to the goal and the penalty)"),
    "PuddleWorld-v0": Recommendation(
        50_000, "as PuddleWorldGrid-v0", "the return (Box observation: DiscretizeObservation or the grid id)"),
    "MountainCarTabular-v0": Recommendation(100_000, "-1 per step", "the return (minus the steps to the goal)"),
    "RandomWalk21-v0": Recommendation(
        20_000, "+1 at the right end, -1 at the left, 0 otherwise (one action: a prediction problem)",
        "RMS error of the learnt values against the true ones (sb3_traces.envs.study.random_walk)"),
}

#: for envs not listed: rl-zoo3's "default" entry and the CLI's run length
DEFAULT = Recommendation(20_000, "the env's own", "evaluate_policy's mean return")


def recommendation(env_id: str) -> Recommendation:
    """The recommendation for ``env_id`` (bare or ``sb3_traces/``-namespaced), else :data:`DEFAULT`."""
    return RECOMMENDED.get(env_id.removeprefix(f"{NAMESPACE}/"), DEFAULT)

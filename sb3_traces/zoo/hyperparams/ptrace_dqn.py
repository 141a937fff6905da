"""rl-zoo3 hyper-parameters of ``ptrace_dqn`` (``--conf-file sb3_traces.zoo.hyperparams.ptrace_dqn``):
``ctrace_dqn``'s for the trial-based tasks. None for the hexapod: pure returns need episodes that
terminate, and the hexapod's only truncate."""

from sb3_traces.zoo.hyperparams.ctrace_dqn import ENTRIES, table

hyperparams = table({env_id: entry for env_id, entry in ENTRIES.items() if env_id != "HexapodContinuous-v0"})

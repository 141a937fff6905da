from sb3_traces.ctrace_dqn.ctrace_dqn import CTraceDQN
from sb3_traces.ctrace_dqn.ptrace_dqn import PTraceDQN
from sb3_traces.ctrace_dqn.segment_buffer import SegmentReplayBuffer

__all__ = ["CTraceDQN", "PTraceDQN", "SegmentReplayBuffer"]

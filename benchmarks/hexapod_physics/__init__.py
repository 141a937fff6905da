"""Experiment 3 on the MuJoCo hexapod (``HexapodPhysics-v0``): references, history dependence,
C-Trace against 1-step Q-learning, SB3 baselines, report (``python -m benchmarks.hexapod_physics``)."""

"""``python -m benchmarks.hexapod_physics --scale quick|paper``: experiment 3 on the MuJoCo hexapod."""

from benchmarks.hexapod_physics.run import main

main()

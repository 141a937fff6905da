"""Throughput: steps per second of every path on the noisy cart-pole (``measure.py``), against the
hand-written compiled loop (``reference_loop.py``). Run with ``python -m benchmarks.throughput``."""

"""Beyond the paper: C-Trace with a neural network (``CTraceDQN``) against DQN and SB3's n-step DQN.

Same network, optimiser, buffer, exploration and step budget for every learner of a domain; only
the regression target differs. The package reads in the order the experiment runs:
:mod:`~benchmarks.deep_ctrace.protocol` (domains, learners, settings, grids),
:mod:`~benchmarks.deep_ctrace.run` (one run and its measures),
:mod:`~benchmarks.deep_ctrace.analysis` (tables, intervals, verdicts),
:mod:`~benchmarks.deep_ctrace.report` (``report.md`` and its figures)::

    python -m benchmarks.deep_ctrace --scale quick   # every domain, 1-2 seeds, short budgets (a few minutes)
    python -m benchmarks.deep_ctrace --scale paper   # the committed grid (its cost: the report)
    python -m benchmarks.deep_ctrace --scale full    # every learner on every suite domain, 10 seeds
"""

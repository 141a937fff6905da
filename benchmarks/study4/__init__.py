"""Study 4, the paper's conclusion: C-Trace against SARSA(lambda), step-size sensitivity (docs/experiments.md).

Pieces, read in order: ``domains.py`` (what is run and scored, the exploration rule),
``env_functions.py`` + ``episodic_loop.py`` (one compiled loop per run, equal to the SB3
``learn()`` path draw for draw), ``run_one.py`` (one run; the sweep's run function),
``grid.py`` (the sweep grid per scale), ``analysis.py`` (means, CIs, best lambda, sensitivity),
``figures.py`` and ``report.py``; ``run.py`` runs the sweep and writes the report (``python -m
benchmarks.study4``).
"""

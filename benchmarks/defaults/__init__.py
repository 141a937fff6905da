"""What the learners' defaults reach (``reach``: ``python -m benchmarks.defaults``) and the sweep
behind the default exploration and learning rate (``exploration``: ``python -m
benchmarks.defaults.exploration``)."""

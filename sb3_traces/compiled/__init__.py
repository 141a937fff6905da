"""The compiled layer: numba's on-disk cache (``cache.py``), the binding of compiled functions
into a loop by name (``binding.py``), the behaviour policy the step contract carries
(``behaviour.py``) and the compiled half of ``learn()`` (``learn_loop.py``).

It imports nothing else of the package, so every other part may build on it. Nothing is imported
here: ``sb3_traces/__init__.py`` installs the cache before any compiled function is defined.
"""

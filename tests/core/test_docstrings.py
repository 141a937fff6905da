"""Docstrings a user reads: every algorithm's names each of its parameters (``help(CTrace)``), and
listings and ``--help`` texts show whole first sentences."""

from __future__ import annotations

import inspect
import re

import numpy as np
import pytest

from sb3_traces.common.docstrings import first_sentence
from sb3_traces.common.tabular_algorithm import TabularAlgorithm
from sb3_traces.registry import TABULAR_ALGOS


def _parameters(cls: type) -> list[str]:
    """What ``cls(...)`` takes: the names of its ``__init__``, and where it passes ``**kwargs`` on
    to the base class without documenting them as one, the base class's less those it ignores."""
    own = list(inspect.signature(cls.__init__).parameters.values())[1:]
    names = [p.name for p in own if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    if any(p.kind is p.VAR_KEYWORD for p in own):
        if ":param kwargs:" in cls.__doc__:
            names.append("kwargs")
        else:
            base = list(inspect.signature(TabularAlgorithm.__init__).parameters)[1:]
            names += [n for n in base if n not in names and n not in cls.ignored_parameters]
    return names


@pytest.mark.parametrize("name", sorted(TABULAR_ALGOS))
def test_every_algorithm_docstring_names_each_constructor_parameter(name):
    cls = TABULAR_ALGOS[name]
    documented = re.findall(r"^:param (\w+):", inspect.getdoc(cls), flags=re.MULTILINE)
    missing = [p for p in _parameters(cls) if p not in documented]
    assert not missing, f"{cls.__name__}'s docstring does not name {missing}"
    assert len(documented) == len(set(documented)), f"{cls.__name__} documents a parameter twice"
    assert "Parameters are those of" not in cls.__doc__


@pytest.mark.parametrize("name", sorted(TABULAR_ALGOS))
def test_every_algorithm_docstring_names_its_paper(name):
    """sb3-contrib's style: a ``Paper:`` line (a link where the paper has one)."""
    assert "Paper:" in TABULAR_ALGOS[name].__doc__


def test_shared_parameters_come_from_the_base_class_text():
    """Written once: CTrace's entry for q_init is the base class's, word for word."""
    from sb3_traces import CTrace

    base = TabularAlgorithm.__doc__.split(":param q_init:")[1].split(":param")[0]
    own = CTrace.__doc__.split(":param q_init:")[1].split(":param")[0]
    assert " ".join(own.split()) == " ".join(base.split())


def test_ignored_parameters_are_accepted_and_change_nothing():
    """AHC's docstring leaves out the exploration parameters because AHC does not use them."""
    from sb3_traces import AHC

    tables = []
    for kwargs in ({}, {"temperature": 0.3, "epsilon": 0.5, "q_init": 7.0, "relative_temperature": 0.9}):
        model = AHC("NoisyCartPoleBoxes-v0", seed=3, **kwargs).learn(600)
        tables.append((model.policy.learning_table.w.copy(), model.policy.learning_table.v.copy()))
    np.testing.assert_array_equal(tables[0][0], tables[1][0])
    np.testing.assert_array_equal(tables[0][1], tables[1][1])


@pytest.mark.parametrize(
    ("doc", "sentence"),
    [
        ("P-Trace (Pendrith & Ryan 1996, Fig. 1) as one compiled\nstep function.\n\nMore.",
         "P-Trace (Pendrith & Ryan 1996, Fig. 1) as one compiled step function."),
        ("Reproduce the paper: run its experiments at one scale and\nwrite ``REPORT.md``. Then more.",
         "Reproduce the paper: run its experiments at one scale and write REPORT.md."),
        ("Learning factor 0.5, e.g. Hexapod-v0. Second.", "Learning factor 0.5, e.g. Hexapod-v0."),
        ("No full stop at all\nacross two lines", "No full stop at all across two lines"),
        (None, ""),
    ],
)
def test_first_sentence(doc, sentence):
    assert first_sentence(doc) == sentence


def test_bench_lists_whole_first_sentences(capsys):
    """Each benchmark of the checkout is described by a whole sentence (it used to be cut at the
    docstring's first line break: "... at one scale and")."""
    from sb3_traces.cli import main

    assert main(["bench"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert {"reproduce", "nonmarkov", "hexapod", "study4", "throughput"} <= {line.split()[0] for line in lines}
    for line in lines:
        assert line.rstrip().endswith((".", ")")), f"cut mid-sentence: {line!r}"
    reproduce = next(line for line in lines if line.startswith("reproduce "))
    assert reproduce.rstrip().endswith("write REPORT.md.")

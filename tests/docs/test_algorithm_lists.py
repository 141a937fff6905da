"""Every list of algorithm names a user reads is the registry's: the README's algorithm table (name
and class of each of ours, SB3's names), the tutorial's lists and its error example."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from sb3_traces.registry import DEEP_TRACE_ALGOS, SB3_ALGOS, TABULAR_ALGOS, get_algorithm

REPO = Path(__file__).resolve().parents[2]
OURS = {**TABULAR_ALGOS, **DEEP_TRACE_ALGOS}


def _quoted(text: str) -> list[str]:
    return re.findall(r"`([^`]+)`", text)


def test_the_readme_algorithm_table_is_the_registry():
    text = (REPO / "README.md").read_text()
    table = text[text.index("| name | class | what it is |"):]
    rows = [line for line in table[: table.index("\n\n")].splitlines()[2:]]
    shown: dict[str, str] = {}
    sb3_names: list[str] = []
    for row in rows:
        names, classes = (cell.strip() for cell in row.strip("|").split(" | ")[:2])
        if classes == "SB3's":
            sb3_names += _quoted(names)
            continue
        assert len(_quoted(names)) == len(_quoted(classes)), row
        for name, cls in zip(_quoted(names), _quoted(classes)):
            assert name not in shown, f"{name} listed twice"
            shown[name] = cls
    assert shown == {name: cls.__name__ for name, cls in OURS.items()}
    assert sorted(sb3_names) == sorted(SB3_ALGOS)


def _sentence(text: str, start: str, end: str) -> str:
    begin = text.index(start)
    return text[begin: text.index(end, begin)]


def test_the_tutorial_lists_every_algorithm_by_its_name():
    text = " ".join((REPO / "docs" / "tutorials.md").read_text().split())
    train = _sentence(text, "trains any name of `sb3_traces.ALGOS` (ours:", ") on any registered env id")
    ours, sb3 = train.split("SB3's:")
    assert sorted(_quoted(ours)[1:]) == sorted(OURS)
    assert sorted(_quoted(sb3)) == sorted(SB3_ALGOS)
    zoo = _sentence(text, "after adding our learners to its registries", "with DQN's")
    tabular, deep = zoo.split("and the deep ones")
    assert sorted(_quoted(tabular)) == sorted(TABULAR_ALGOS)
    assert sorted(_quoted(deep)) == sorted(DEEP_TRACE_ALGOS)


def test_the_tutorial_s_unknown_algorithm_example_is_the_message_printed():
    with pytest.raises(ValueError) as error:
        get_algorithm("ctrac")
    assert f"sb3-traces train: error: {error.value}\n" in (REPO / "docs" / "tutorials.md").read_text()

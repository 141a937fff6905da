"""The README and docs/ say what the code does: the environment table is ``sb3_traces.recommended``,
the three project documents exist and are linked, and every local link resolves."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from sb3_traces.recommended import RECOMMENDED

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
DOCUMENTS = ("docs/algorithms.md", "docs/design.md", "docs/experiments.md", "docs/tutorials.md")


def _block(text: str, name: str) -> str:
    match = re.search(rf"<!-- {name}:.*?-->\n(.*?)<!-- /{name} -->", text, flags=re.DOTALL)
    assert match, f"no <!-- {name} --> block"
    return match.group(1)


def test_the_environment_table_is_the_recommendations():
    rows = [line for line in _block(README.read_text(), "env-table").splitlines() if line.startswith("| `")]
    table = {}
    for row in rows:
        env_id, reward, evaluate, run = (cell.strip() for cell in row.strip("|").split(" | "))
        table[env_id.strip("`")] = (reward, evaluate, run)
    assert set(table) == set(RECOMMENDED)
    for env_id, recommendation in RECOMMENDED.items():
        assert table[env_id] == (recommendation.reward, recommendation.evaluate,
                                 f"{recommendation.n_timesteps:,} steps"), env_id


def test_the_defaults_table_is_the_committed_report_s():
    report = (REPO / "benchmarks" / "results" / "defaults" / "report.md").read_text()
    first = report[report.index("\n|"):]  # the report's first table (the rates table follows it)
    table = [line for line in first[: first.index("\n\n") + 1].splitlines() if line.startswith("|")]
    shown = [line for line in _block(README.read_text(), "defaults-table").splitlines() if line.startswith("|")]
    assert table and shown == table


def test_the_readme_links_the_project_documents():
    text = README.read_text()
    for document in DOCUMENTS:
        assert (REPO / document).is_file()
        assert f"]({document})" in text, f"the README does not link {document}"


@pytest.mark.parametrize("document", ["README.md", *DOCUMENTS])
def test_every_local_link_resolves(document):
    path = REPO / document
    for target in re.findall(r"\]\(([^)\s]+)\)", path.read_text()):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue
        assert (path.parent / target.split("#")[0]).exists(), f"{document} links {target}, which does not exist"


def test_the_first_python_snippet_shows_its_curves_in_tensorboard(tmp_path, monkeypatch):
    """The README's first Python block, run verbatim: its TensorBoard run has SB3's scalars,
    several points each (a hexapod episode is 1,000 steps, so 100 episodes would be none)."""
    from tests.ecosystem.events import load_run, scalars

    snippet = README.read_text().split("```python\n", 1)[1].split("```", 1)[0]
    assert 'CTrace("Hexapod-v0", tensorboard_log="runs"' in snippet
    monkeypatch.chdir(tmp_path)
    exec(compile(snippet, "README.md", "exec"), {})  # noqa: S102 (the documented example, verbatim)
    run = load_run(tmp_path / "runs")
    for tag in ("rollout/ep_rew_mean", "train/temperature", "train/mean_abs_q"):
        assert len(scalars(run, tag)) >= 5

"""The study's quick scale runs end to end (as CI runs it), writes its report and figures, and a
rerun resumes from the results file instead of redoing runs."""

from __future__ import annotations

from benchmarks.study4.run import FIGURES, main, run
from benchmarks.study4.grid import SCALES, study_grid


def test_quick_scale_writes_report_figures_and_resumes(tmp_path):
    report = run("quick", tmp_path, max_workers=1)
    assert report == tmp_path / "REPORT.md"
    text = report.read_text()
    for title in ("puddle-world", "mountain-car", "pole-and-cart", "21-state random walk"):
        assert f"### {title}" in text
        assert f"**{title}**:" in text  # a verdict line per domain
    assert "Scale **quick**: 3 seeds" in text and "smoke test" in text
    for name in FIGURES:
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    results = tmp_path / "results_quick.jsonl"
    lines = results.read_text().splitlines()
    assert len(lines) == len(study_grid(SCALES["quick"]))
    assert main(["--scale", "quick", "--out", str(tmp_path), "--workers", "1"]) == 0
    assert results.read_text().splitlines() == lines  # nothing rerun
    assert report.read_text() == text  # same records, same report

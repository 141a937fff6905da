"""Study 4's section of REPORT.md: its headline table, read from its own report."""

from __future__ import annotations

from pathlib import Path


def summary(report: Path, out: Path) -> list[str]:
    """Section 4: the conclusion's step-size study (its own report, linked, with its headline table)."""
    text = report.read_text()
    start = text.find("| domain |")
    table = text[start:text.find("\n\n", start)] if start >= 0 else ""
    # the claim-by-claim findings, with their caveats (e.g. a flat curve that is uniformly weak)
    heading = text.find("## The paper's summary, claim by claim")
    findings = text[text.find("\n\n", heading) + 2:text.find("\n\n## ", heading)].strip() if heading >= 0 else ""
    link = report.relative_to(out).as_posix()
    return [
        "## 4. The conclusion's study: C-Trace against SARSA(lambda), step-size sensitivity",
        "",
        f"Set-up, sensitivity measure, claim-by-claim verdicts and discussion: [{link}]({link}).",
        "",
        table,
        "",
        *([findings, ""] if findings else []),
        f"![score against step size]({report.parent.relative_to(out).as_posix()}/step_size_sensitivity.png)",
        "",
    ]

"""The study's report section (Markdown): set-up, per-domain tables, the verdict on each of the
paper's claims, and, at the paper scale, the discussion written after reading those results."""

from __future__ import annotations

import math
from pathlib import Path

from benchmarks.common.verdicts import Interval, Verdict, judge
from benchmarks.study4.analysis import BOOTSTRAP, CONFIDENCE, CTRACE, TOLERANCE, DomainSummary, verdicts
from benchmarks.study4.domains import DOMAINS, GAMMA
from benchmarks.study4.grid import Scale
from benchmarks.study4.run_one import SARSA_TRACE

DISCUSSION = Path(__file__).with_name("discussion_paper.md")


def _number(value: float, digits: int = 3) -> str:
    if not math.isfinite(value):
        return "–"
    if abs(value) >= 1e6:
        return f"{value:.2e}"
    return f"{value:.{digits}g}" if abs(value) < 10 ** digits else f"{value:.0f}"


def _loss(value: float) -> str:
    """A sensitivity L (or its difference) to 3 decimals; huge values of a diverged run as x.xxe+N."""
    return f"{value:.3f}" if abs(value) < 1e3 else f"{value:.2e}"


def _interval(low: float, high: float, digits: int = 3) -> str:
    return f"[{_number(low, digits)}, {_number(high, digits)}]"


def _supplement(scale: Scale) -> str:
    if not scale.accumulating_lambdas:
        return ""
    values = ", ".join(f"{lam:g}" for lam in scale.accumulating_lambdas)
    return f" (and, as a supplement not tuned over, accumulating traces at λ = {values})"


def _setup(scale: Scale, command: str, n_runs: int, steps: int) -> list[str]:
    budgets = ", ".join(f"{d.title} {d.episodes[scale.name]}" for d in DOMAINS.values())
    return [
        f"Scale **{scale.name}**: {len(scale.seeds)} seeds per cell (seeds {scale.seeds[0]}–{scale.seeds[-1]}), "
        f"step sizes {', '.join(f'{a:g}' for a in scale.step_sizes)} (log-uniform), SARSA(λ) at λ ∈ "
        f"{{{', '.join(f'{lam:g}' for lam in scale.lambdas)}}} with {SARSA_TRACE} traces{_supplement(scale)}; {n_runs} runs, "
        f"{steps:,} environment steps in all. Budget (episodes; trials for the pole-and-cart): {budgets}.",
        "",
        f"Command: `{command}`",
        "",
        "- Domains and scores (`benchmarks/study4/domains.py`): puddle-world (`PuddleWorldGrid-v0`) and "
        "mountain-car (`MountainCarTabular-v0`), mean return per episode over the budget; pole-and-cart "
        "(`NoisyCartPoleBoxes-v0`, no noise, r = −1 at failure), mean trial length in steps; the 21-state "
        "random walk (`RandomWalk21-v0`), RMS error of the value table against the exact values after each "
        "episode, averaged over the budget (lower is better). Every score is an area under the learning "
        "curve, so it rewards learning fast.",
        f"- Exploration, one rule fixed before any run and the same for both algorithms: ε-greedy from "
        f"Q = 0 (optimistic here), ε = 0.1 in the two grid worlds, ε = 0.01 on the pole-and-cart; the walk "
        f"has one action. γ = {GAMMA} everywhere. C-Trace cuts its traces at every non-policy action, "
        f"SARSA(λ) learns the ε-greedy policy's values (on-policy).",
        f"- Each run is the SB3 model (`CTrace(...)`, `SarsaLambda(...)`) stepped in one compiled loop equal "
        f"to its `learn()` path (tests/study4); the grid runs on `sb3_traces.sweep` (resumable JSONL).",
        f"- Intervals: ± is the {CONFIDENCE:.0%} Student-t half-width over seeds of a cell mean; [low, high] "
        f"are {CONFIDENCE:.0%} percentile-bootstrap intervals ({BOOTSTRAP} resamples of seeds, all cells of a "
        f"domain resampled jointly).",
        f"- Sensitivity L = mean over the step-size grid of (peak − score(step size)) / R, with R the range of "
        f"the cell means of C-Trace and replacing-trace SARSA(λ) in the domain: 0 = every step size as good as the best, 1 = as bad as the worst "
        f"cell. \"Tolerant range\" = the decades of step size within {TOLERANCE:.0%} of R of the variant's own "
        f"peak; \"near-best share\" = the share of the grid within {TOLERANCE:.0%} of R of the domain's best "
        f"cell (L alone would call a uniformly poor learner insensitive). "
        f"Tuned SARSA(λ) = the λ with the best peak in the domain (replacing traces). ΔPeak and ΔL are C-Trace minus tuned "
        f"SARSA(λ), in the domain's performance (ΔPeak > 0: C-Trace better; for the walk, peak is the "
        f"lowest error and ΔPeak > 0 means C-Trace's error is *lower*; ΔL < 0: C-Trace less sensitive).",
    ]


def _summary_table(summaries: dict[str, DomainSummary]) -> list[str]:
    lines = [
        "| domain | C-Trace best β: peak | tuned SARSA(λ), best α: peak | ΔPeak | L C-Trace | L SARSA | ΔL "
        "| near-best share C-Trace / SARSA | speed | sensitivity |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summaries.values():
        c, t = s.variants[CTRACE], s.variants[s.tuned]
        v = verdicts(s)
        lines.append(
            f"| {s.domain.title} | {c.best_step_size:g}: {_number(c.peak)} {_interval(*c.peak_ci)} "
            f"| {s.tuned}, {t.best_step_size:g}: {_number(t.peak)} {_interval(*t.peak_ci)} "
            f"| {_number(s.peak_difference)} {_interval(*s.peak_difference_ci)} "
            f"| {_loss(c.sensitivity)} {_interval(*c.sensitivity_ci, 2)} | {_loss(t.sensitivity)} {_interval(*t.sensitivity_ci, 2)} "
            f"| {s.sensitivity_difference:+.3f} {_interval(*s.sensitivity_difference_ci, 2)} "
            f"| {c.near_best_share:.2f} / {t.near_best_share:.2f} | {v['speed']} | {v['sensitivity']} |"
        )
    return lines


def _domain_section(s: DomainSummary) -> list[str]:
    lines = [
        f"### {s.domain.title}",
        "",
        f"{s.domain.score_label} ({'higher' if s.domain.higher_is_better else 'lower'} is better); "
        f"range R of cell means = {_number(s.value_range)}; {s.seeds} seeds per cell.",
        "",
        "| variant | best step size | peak [CI] | L [CI] | tolerant range (decades) | near-best share of grid | diverged runs |",
        "|---|---|---|---|---|---|---|",
    ]
    for v in s.variants.values():
        mark = " (tuned)" if v.name == s.tuned else ""
        lines.append(
            f"| {v.name}{mark} | {v.best_step_size:g} | {_number(v.peak)} {_interval(*v.peak_ci)} "
            f"| {_loss(v.sensitivity)} {_interval(*v.sensitivity_ci, 2)} | {v.tolerant_decades:.2f} | {v.near_best_share:.2f} | {int(v.diverged.sum())} |"
        )
    steps = next(iter(s.variants.values())).step_sizes
    lines += ["", "Score per step size (mean ± 95 % t half-width):", "",
              "| variant | " + " | ".join(f"{a:g}" for a in steps) + " |",
              "|---|" + "---|" * len(steps)]
    for v in s.variants.values():
        cells = [f"{_number(m)} ± {_number(h, 2)}" for m, h in zip(v.means, v.half_widths)]
        lines.append(f"| {v.name} | " + " | ".join(cells) + " |")
    return lines + [""]


def claim_verdicts(s: DomainSummary) -> dict[str, Verdict]:
    """The paper's two claims for one domain, judged by the one rule (``benchmarks/common/verdicts.py``)
    on the bootstrap intervals: "similar learning rates" = ΔPeak within ``TOLERANCE`` of the range R
    (on the chain the claim is the reverse: TD(λ) faster by more than that, ΔPeak below -TOLERANCE R);
    "much lower sensitivity for C-Trace" = ΔL below -``TOLERANCE``."""
    tolerance = TOLERANCE * s.value_range
    peak = Interval(s.peak_difference, *s.peak_difference_ci)
    speed = (judge(peak, below=-tolerance) if s.domain.name == "chain"
             else judge(peak, above=-tolerance, below=tolerance))
    sensitivity = judge(Interval(s.sensitivity_difference, *s.sensitivity_difference_ci), below=-TOLERANCE)
    return {"speed": speed, "sensitivity": sensitivity}


def _findings(summaries: dict[str, DomainSummary]) -> list[str]:
    lines = []
    for s in summaries.values():
        judged, measured = claim_verdicts(s), verdicts(s)
        speed = "TD(λ) learned markedly faster" if s.domain.name == "chain" else "similar learning rates"
        speed += f" — {judged['speed'].verdict} (measured: {measured['speed']}, ΔPeak {_number(s.peak_difference)} " \
                 f"{_interval(*s.peak_difference_ci)}, {TOLERANCE:g} R = {_number(TOLERANCE * s.value_range)})"
        sens = (f"much lower sensitivity for C-Trace — {judged['sensitivity'].verdict} (measured: "
                f"{measured['sensitivity']}, ΔL {s.sensitivity_difference:+.3f} {_interval(*s.sensitivity_difference_ci, 2)} "
                f"against -{TOLERANCE:g})")
        if s.sensitivity_difference < 0 and s.variants[CTRACE].near_best_share == 0.0:
            sens += (f"; no C-Trace step size comes within {TOLERANCE:.0%} of R of the best cell, so its "
                     "flatness is partly uniform weakness")
        lines.append(f"- **{s.domain.title}**: {speed}; {sens}.")
    return lines


def write_report(
    summaries: dict[str, DomainSummary], scale: Scale, out_dir: Path, figure_names: tuple[str, str],
    command: str, n_runs: int, steps: int,
) -> Path:
    """Write ``REPORT.md`` in ``out_dir`` and return its path."""
    lines = [
        "# Study 4: C-Trace against SARSA(λ), learning speed and step-size sensitivity",
        "",
        "The paper's conclusion (Pendrith & Ryan 1996) reports, without curves, a preliminary study: C-Trace "
        "against SARSA(λ) with λ tuned per domain on puddle-world, mountain-car, pole-and-cart and a "
        "21-state Markov chain, with similar learning rates but much lower step-size sensitivity for "
        "C-Trace, except on the chain, where TD(λ) learned markedly faster. This section measures it.",
        "",
        "## Set-up",
        "",
        *_setup(scale, command, n_runs, steps),
        "",
        "## Results",
        "",
        f"![score against step size]({figure_names[0]})",
        "",
        f"![learning curves at the best step size]({figure_names[1]})",
        "",
        *_summary_table(summaries),
        "",
        "## The paper's summary, claim by claim (verdicts by the one rule on the intervals above)",
        "",
        *_findings(summaries),
        "",
    ]
    if scale.name == "paper" and DISCUSSION.exists():
        lines += ["## Discussion", "", DISCUSSION.read_text().strip(), ""]
    elif scale.name != "paper":
        lines += [f"*Quick scale ({len(scale.seeds)} seeds, short budgets): a smoke test of the pipeline; "
                  "its verdicts are not evidence. See the paper-scale report.*", ""]
    lines += ["## Per domain", ""]
    for s in summaries.values():
        lines += _domain_section(s)
    path = out_dir / "REPORT.md"
    path.write_text("\n".join(lines))
    return path

"""The cart-pole experiment's report (``report.md``) and figures, from its results files
(``python -m benchmarks.cartpole --scale paper --report-only`` rewrites them without running anything)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.cartpole import protocol
from benchmarks.cartpole.analysis import censored_median
from benchmarks.cartpole.claims import (
    Claim,
    Condition,
    claims_of,
    conditions,
    display,
    models_similar,
    temperature_claims,
)
from benchmarks.cartpole.exploration_rule import choice_stability
from benchmarks.cartpole.figures import write_figure
from benchmarks.common.markdown import markdown_table
from benchmarks.common.stats import format_ci
from benchmarks.common.verdicts import evidence_key, tally, tally_text
from benchmarks.common.worker_time import worker_seconds
from sb3_traces.sweep import ResultsFile

CENSORED = (
    "A run is *censored* when it hit a cap (1,000,000 trials or 50,000,000 steps at the paper scale, whichever "
    "came first; a run the step cap stopped with fewer than 1,000 times the fastest median's trials is continued "
    "to 500,000,000 steps) before any trial balanced 10,000 steps: its learning time is only known to exceed the "
    "trials it ran. A cell's median is then given as a bound: `≥ N` when half the runs or more are censored (N = the median "
    "with each censored run at its trials so far), otherwise exact or bracketed `a-b`; `(k/n c)` counts censored "
    "runs. Intervals of medians are distribution-free 95 % order-statistic intervals (`∞`: the upper end falls on a "
    "censored run). A censored run scores 0 robustness."
)


def chosen_temperatures(tuning: list[dict[str, Any]]) -> dict[str, float]:
    return protocol.choose(tuning)[0]


def seeds_of(records) -> list[int]:
    return sorted({r["key"]["seed"] for r in records})


def split(records: list[dict[str, Any]]) -> tuple[list, list, list, list]:
    """``(tuning, primary, variants, deep)`` from the records ``benchmarks.cartpole.run.run`` returns: tuning runs by
    their seeds, the primary grid = the literal reading from random starts with the rule's T."""
    deep = [r for r in records if r["key"]["domain"] == protocol.DEEP_DOMAIN]
    tabular = [r for r in records if r["key"]["domain"] == protocol.DOMAIN]
    tuning = [r for r in tabular if r["key"]["seed"] >= protocol.TUNING_SEEDS_FROM]
    chosen = chosen_temperatures(tuning)

    def is_primary(record) -> bool:
        s, name = record["key"]["settings"], record["key"]["algorithm"]
        return (s["reading"] == "literal" and s["env"]["start_state"] == "random"
                and (name in protocol.OWN_EXPLORATION or s["hyper"]["temperature"] == chosen[name]))

    reported = [r for r in tabular if r["key"]["seed"] < protocol.TUNING_SEEDS_FROM]
    return tuning, [r for r in reported if is_primary(r)], [r for r in reported if not is_primary(r)], deep


def all_conditions(primary, variants, chosen) -> dict[tuple[str, str, str], Condition]:
    return conditions([*primary, *variants], chosen)


def primary_conditions(primary, chosen) -> list[Condition]:
    grouped = conditions(primary, chosen)
    return [grouped[key] for key in sorted(grouped, key=lambda k: protocol.NOISE_MODELS.index(k[2]))]


def runs_per_cell(*of: Condition) -> str:
    """The runs per (learner, level) cell of conditions, as "6" or "3-7"."""
    read = [c.cells[c.key(name)] for c in of for name in {n for n, _ in c.cells} if c.key(name) in c.cells]
    counts = sorted({len(results) for by_level in read for results in by_level.values()})
    return f"{counts[0]}" if len(counts) == 1 else f"{counts[0]}-{counts[-1]}"


def _with_runs(found: list[Claim], *of: Condition) -> list[Claim]:
    """The claims with the runs per cell in their condition: a verdict on fewer than 6 runs has no
    intervals behind it (medians only)."""
    for claim in found:
        claim.condition += f" [{runs_per_cell(*of)} runs per cell]"
    return found


def claims(primary, variants, chosen) -> list[Claim]:
    """Every claim per condition (primary first), the two models' comparison, the temperature rows."""
    grouped = conditions(primary, chosen)
    variant_grouped = conditions(variants, chosen)
    found: list[Claim] = []
    for condition in primary_conditions(primary, chosen):
        found += _with_runs(claims_of(condition), condition)
    literal = [grouped.get(("literal", "random", m)) for m in protocol.NOISE_MODELS]
    if all(literal):
        found += _with_runs([c for c in [models_similar(*literal)] if c is not None], *literal)
    for key, condition in sorted(variant_grouped.items()):
        if key[0] != "literal" or key[1] != "random":
            found += _with_runs(claims_of(condition), condition)
    zero = [variant_grouped.get(("literal", "zero", m)) for m in protocol.NOISE_MODELS]
    if all(zero):
        found += _with_runs([c for c in [models_similar(*zero)] if c is not None], *zero)
    # the temperature variants: claim (1) with the Boltzmann learners at 0.01 and at 0.02
    merged = conditions([*primary, *variants], chosen)
    for key in sorted(merged):
        if key[1] == "random":
            for t in protocol.CLAIM_TEMPERATURES:
                found += _with_runs(temperature_claims(merged[key], (t,)), merged[key].at(
                    {n: t for n in protocol.BOLTZMANN_LEARNERS}))
    return judged_once(found)


def judged_once(found: list[Claim]) -> list[Claim]:
    """Each claim once per set of runs: a row whose runs are all in an earlier row of the same claim
    is left out (at 0 % the two noise models run the same runs, and so do the readings: no noise)."""
    kept: list[Claim] = []
    for claim in found:
        if not any(k.claim == claim.claim and claim.runs <= k.runs for k in kept):
            kept.append(claim)
    return kept


def claims_tally(found: list[Claim]) -> str:
    """The verdicts counted once per distinct (claim, runs) pair (``verdicts.tally``)."""
    return tally_text(tally((c.claim, evidence_key(sorted(c.runs)), c.verdict) for c in found))


def learner_names(records) -> list[str]:
    present = {r["key"]["algorithm"] for r in records}
    return [n for n in protocol.LEARNERS if n in present]


def condition_tables(condition: Condition, names: list[str]) -> list[str]:
    """Learning time and robustness per level and learner."""
    levels = condition.levels()
    header = ["noise", *[display(n) for n in names]]
    times, robust, caps = [], [], Counter()
    for level in levels:
        row_t, row_r = [f"{level:.1%}"], [f"{level:.1%}"]
        for n in names:
            results = condition.results(n, level)
            if not results:
                row_t.append("-")
                row_r.append("-")
                continue
            row_t.append(censored_median(results).text())
            row_r.append(format_ci([r["robustness"] for r in results], 1, within=(0, protocol.RESTARTS)))
            caps.update(r["stopped_by"] for r in results if r["censored"])
        times.append(row_t)
        robust.append(row_r)
    seeds = sorted({len(condition.results(n, level)) for n in names for level in levels if condition.results(n, level)})
    cap_text = ", ".join(f"{count} by {cap.replace('max_total_steps', 'the step cap').replace('max_trials', 'the trial cap')}"
                         for cap, count in caps.most_common()) or "none"
    return [f"### {condition.label}", "",
            f"Runs per cell: {'/'.join(map(str, seeds))}. Censored runs: {cap_text}.", "",
            "Trials to criterion: median [95 % interval] (censored / runs).", "",
            markdown_table(header, times), "",
            "Robustness (0-20): mean ± 95 % t half-width; censored runs score 0.", "",
            markdown_table(header, robust), ""]


def tuning_section(tuning: list[dict[str, Any]]) -> list[str]:
    chosen, medians = protocol.choose(tuning)
    stability = choice_stability(tuning, protocol.tuning_score, higher_is_better=False, statistic=np.median)
    temperatures = sorted({t for by_t in medians.values() for t in by_t})
    rows = []
    for name in protocol.BOLTZMANN_LEARNERS:
        if name not in medians:
            continue
        cells = []
        for t in temperatures:
            scores = [protocol.tuning_score(r) for r in tuning if r["key"]["algorithm"] == name
                      and float(r["key"]["settings"]["hyper"]["temperature"]) == t]
            q1, q3 = np.quantile(scores, [0.25, 0.75])
            censored = sum(r["result"]["censored"] for r in tuning if r["key"]["algorithm"] == name
                           and float(r["key"]["settings"]["hyper"]["temperature"]) == t)
            cells.append(f"{medians[name][t]:,.0f} [{q1:,.0f}-{q3:,.0f}]" + (f" ({censored} c)" if censored else ""))
        shares = ", ".join(f"{t:g}: {share:.0%}" for t, share in stability[name].items() if share > 0)
        rows.append([display(name), *cells, f"{chosen[name]:g}", shares])
    seeds = sorted({r["key"]["seed"] for r in tuning})
    return ["## Exploration: one rule for every Boltzmann learner (`benchmarks/cartpole/exploration_rule.py`)", "",
            f"Zero noise, random starts, tuning seeds {seeds[0]}-{seeds[-1]} ({len(seeds)}, disjoint from the reported "
            "seeds 0-19); score = trials to criterion, a censored run at its trials so far; the rule takes the lowest "
            "median (ties: the larger T). Cells: median [quartiles] of the tuning seeds. Stability: the share of 1,000 "
            "bootstrap resamples of the tuning seeds in which the rule picks each T.", "",
            markdown_table(["learner", *[f"T = {t:g}" for t in temperatures], "chosen T", "stability of the choice"], rows),
            ""]


def deep_section(deep: list[dict[str, Any]]) -> list[str]:
    if not deep:
        return []
    by_cell: dict[tuple[str, str], dict[float, list[dict[str, Any]]]] = {}
    for r in deep:
        s = r["key"]["settings"]
        by_cell.setdefault((r["key"]["algorithm"], s["noise_model"]), {}).setdefault(s["noise_level"], []).append(r["result"])
    levels = sorted({level for cells in by_cell.values() for level in cells})
    rows = []
    for (name, model), cells in sorted(by_cell.items()):
        for metric in ("trials", "robustness"):
            row = [f"{name.upper()} (SB3)", model, metric]
            for level in levels:
                results = cells.get(level)
                if not results:
                    row.append("-")
                elif metric == "trials":
                    row.append(censored_median(results).text(interval=False))
                else:
                    row.append(format_ci([x["robustness"] for x in results], 1, within=(0, protocol.RESTARTS)))
            rows.append(row)
    caps = deep[0]["key"]["settings"]
    return ["## SB3's deep baselines (an earlier protocol, kept and labelled)", "",
            f"`{protocol.DEEP_DOMAIN}` (the four continuous variables, +1 per step), SB3 defaults by the rule in "
            f"`benchmarks/common/deep_baselines.py`, the same criterion and frozen robustness test, but **the protocol of an "
            f"earlier run**: zero start states, the literal reading, caps {caps['max_trials']:,} trials or "
            f"{caps['max_steps']:,} steps. Hours to redo at SB3's speed, so not rerun: they are not comparable cell "
            f"for cell with the tabular runs above (other start states and caps). {len(deep)} runs "
            "(`deep_results.jsonl`); cells: median trials (censored / runs) and robustness mean ± CI.", "",
            markdown_table(["algorithm", "model", "metric", *[f"{level:.0%}" for level in levels]], rows), ""]


def _outcome(result: dict[str, Any]) -> dict[str, Any]:
    """A run's result without its CPU time (which varies with the machine's load)."""
    return {k: v for k, v in result.items() if k != "cpu_s"}


def readings_agree_at_zero(primary, variants) -> str:
    """The readings differ only in the noise: at level 0 their runs must be identical (a check)."""
    literal = {(r["key"]["algorithm"], r["key"]["seed"], str(r["key"]["settings"]["hyper"])): _outcome(r["result"])
               for r in primary if r["key"]["settings"]["env"]["noise_level"] == 0.0}
    compared = same = 0
    for r in variants:
        env = r["key"]["settings"]["env"]
        if env["noise_level"] != 0.0 or env["start_state"] != "random" or r["key"]["settings"]["reading"] == "literal":
            continue
        twin = literal.get((r["key"]["algorithm"], r["key"]["seed"], str(r["key"]["settings"]["hyper"])))
        if twin is not None:
            compared += 1
            same += twin == _outcome(r["result"])
    return (f"Check: at 0 % every reading is the same task; {same} of {compared} variant runs at 0 % equal the primary "
            "run with the same learner, seed and settings." if compared else "")


def censoring_summary(primary, variants) -> str:
    """How far the caps reach: the censored runs' lower bounds against the fastest median at 0 %."""
    records = [*primary, *variants]
    censored = [r["result"] for r in records if r["result"]["censored"]]
    if not censored:
        return "No run was censored."
    caps = Counter(r["stopped_by"] for r in censored)
    bounds = np.array([r["trials"] for r in censored], dtype=float)
    text = (f"{len(censored):,} of {len(records):,} reported runs are censored: {caps.get('max_total_steps', 0):,} by "
            f"the step cap, {caps.get('max_trials', 0):,} by the trial cap. Their lower bounds run from "
            f"{bounds.min():,.0f} to {bounds.max():,.0f} trials (median {np.median(bounds):,.0f})")
    found = protocol.fastest_median(primary)
    if found:
        fastest, name = found
        text += (f": {bounds.min() / fastest:,.0f}-{bounds.max() / fastest:,.0f}x the fastest median at 0 % "
                 f"({display(name)}, {fastest:,.0f} trials). A step-capped run's bound is low where its trials were "
                 "long: it balanced for a while in every trial without reaching the criterion")
    text += "."
    continued = [r for r in records if r["key"]["settings"]["max_steps"] > protocol.CAPS["max_steps"]]
    if continued:
        learnt = sum(not r["result"]["censored"] for r in continued)
        text += (f" Continued from the {protocol.CAPS['max_steps']:,}-step cap to {protocol.CONTINUATION['max_steps']:,} "
                 f"steps (their bound at the first cap was below {protocol.CONTINUATION['bound_factor']:,}x the fastest "
                 f"median at that cap): {len(continued):,} runs, of which {learnt:,} then reached the criterion and "
                 f"{len(continued) - learnt:,} stayed censored; the tables and figures use the continuations.")
    return text


def continuation_text(scale: str) -> str:
    continuation = protocol.SCALES[scale].get("continuation")
    if not continuation:
        return ""
    return (f", and a run the step cap stopped with fewer than {continuation['bound_factor']:,} times the fastest "
            f"median's trials continued to {continuation['max_steps']:,} steps")


def superseded(out: Path, *groups) -> list[dict[str, Any]]:
    """The first legs of the continued runs among ``groups``, read from ``out``'s results files: the
    continuations replace them in every table (and re-ran them from step 0), but they were run."""
    caps = {protocol.without_step_cap(r): r["key"]["settings"]["max_steps"] for group in groups for r in group}
    legs = []
    for name in ("results.jsonl", "variants.jsonl"):
        path = out / name
        if path.exists():
            for record in ResultsFile(path).read():
                cap = caps.get(protocol.without_step_cap(record))
                if cap is not None and record["key"]["settings"]["max_steps"] < cap:
                    legs.append(record)
    return legs


def write_report(scale: str, out: Path, tuning, primary, variants, deep) -> str:
    """``report.md`` and the figures in ``out``."""
    chosen = chosen_temperatures(tuning)
    names = learner_names(primary)
    primary_c = primary_conditions(primary, chosen)
    write_figure(primary_c, names, out / "learning_time.png", "learning time",
                 "Noisy pole-and-cart, literal reading: trials to criterion (median, 95 % interval; hollow + arrow: "
                 "censored median, a lower bound)")
    write_figure(primary_c, names, out / "robustness.png", "robustness",
                 "Noisy pole-and-cart, literal reading: robustness (frozen greedy policy, 20 restarts; censored runs 0)")
    grouped = conditions(variants, chosen)
    readings = [c for c in primary_c if c.model == "proportional"] + [
        grouped[k] for k in sorted(grouped) if k[0] != "literal" and k[1] == "random"]
    figures = ["![learning time](learning_time.png)", "", "![robustness](robustness.png)", ""]
    if len(readings) > 1:
        write_figure(readings, names, out / "readings_learning_time.png", "learning time",
                     "Model 1 under each reading of the noise (labelled alternatives, not the paper's): trials to criterion")
        write_figure(readings, names, out / "readings_robustness.png", "robustness",
                     "Model 1 under each reading of the noise: robustness")
        figures += ["![readings: learning time](readings_learning_time.png)", "",
                    "![readings: robustness](readings_robustness.png)", ""]
    found = claims(primary, variants, chosen)
    first_legs = superseded(out, primary, variants)
    caps = protocol.SCALES[scale]["caps"]
    temperatures = ", ".join(f"{display(n)} {t:g}" for n, t in chosen.items())
    readings_text = "; ".join(f"**{name}**: {why}" for name, why in protocol.READING_WHY.items())
    lines = [
        f"# Noisy pole-and-cart ({scale} scale)",
        "",
        f"{len(primary):,} primary runs (the literal reading, both noise models, {runs_per_cell(*primary_c)} seeds per cell) and "
        f"{len(variants):,} variant runs; {worker_seconds([*tuning, *primary, *variants, *first_legs]) / 3600:.2f} worker-hours "
        f"(wall time per run on a shared 2-core machine; {worker_seconds(first_legs) / 3600:.2f} of them the first legs of the "
        f"{len(first_legs)} continued runs). Caps: {caps['max_trials']:,} trials or {caps['max_steps']:,} steps, "
        f"whichever first (recorded per run as `stopped_by`){continuation_text(scale)}. Criterion: one trial of {protocol.CRITERION:,} steps. "
        f"Learning trials start from uniform random states in ±0.05 per variable (ours: the paper does not say); the "
        f"zero start is a labelled variant. Robustness: {protocol.RESTARTS} frozen greedy restarts from such states, "
        f"seeds {protocol.ROBUSTNESS_SEED:,} + run seed. Every run is given learning rate {protocol.LEARNING_RATE} "
        f"(the paper's), gamma {protocol.GAMMA} (ours; AHC {protocol.AHC_GAMMA}, pole.c's), initial table value "
        f"{protocol.Q_INIT} (ours: the paper gives none) and T by the exploration rule: {temperatures}. BOXES "
        f"(Sammut & Law's, the paper's, and the classic) act greedily on their statistics, AHC samples its actor.",
        "",
        f"Readings of the noise (the paper's text leaves it open; the literal one is primary, the others are "
        f"labelled alternatives, run on model 1 only and never the paper's): {readings_text}.",
        "",
        CENSORED,
        "",
        censoring_summary(primary, variants),
        "",
        *figures,
        "## The paper's claims, per reading, model and temperature",
        "",
        "Thresholds (ours, since the claims are qualitative): `benchmarks/cartpole/claims.py`. "
        f"Verdicts by the one rule (docs/experiments.md): {claims_tally(found)}. A claim is judged once "
        "per set of runs: at 0 % the noise models and readings share their runs, so claim (2) has one row "
        "per start state.",
        "",
        markdown_table(["claim", "reading, model", "measured", "verdict"], [c.row() for c in found]),
        "",
        "## Per-level results",
        "",
    ]
    for condition in primary_c:
        lines += condition_tables(condition, names)
    for key in sorted(grouped):
        if key[0] != "literal" or key[1] != "random":  # (the literal one holds only the temperature variant)
            lines += condition_tables(grouped[key], names)
    lines += temperature_tables(variants, chosen)
    lines += tuning_section(tuning)
    lines += deep_section(deep)
    check = readings_agree_at_zero(primary, variants)
    if check:
        lines += [check, ""]
    lines += [f"Command: `python -m benchmarks.cartpole --scale {scale}`; raw results: `tuning.jsonl`, `results.jsonl`, "
              "`variants.jsonl`, `deep_results.jsonl`.", ""]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


def temperature_tables(variants, chosen) -> list[str]:
    """The Boltzmann learners at the claim temperatures other than their chosen one."""
    rows = []
    by = {}
    for r in variants:
        name, s = r["key"]["algorithm"], r["key"]["settings"]
        t = s["hyper"]["temperature"]
        if name not in protocol.BOLTZMANN_LEARNERS or t == chosen.get(name):
            continue
        env = s["env"]
        by.setdefault((s["reading"], env["noise_model"], name, t), {}).setdefault(env["noise_level"], []).append(r["result"])
    if not by:
        return []
    for (reading, model, name, t), cells in sorted(by.items()):
        rows.append([reading, model, display(name), f"{t:g}",
                     "; ".join(f"{level:.0%}: {censored_median(v).text(interval=False)}" for level, v in sorted(cells.items()))])
    return ["### The temperature variant", "",
            "The Boltzmann learners at the claim temperatures (0.01, 0.02) other than the rule's choice; median trials "
            "to criterion per level (censored / runs).", "",
            markdown_table(["reading", "model", "learner", "T", "median trials per level"], rows), ""]

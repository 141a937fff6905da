"""The hexapod experiment's ``report.md`` and figures, from the records of ``hexapod.run``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common.markdown import markdown_table
from benchmarks.common.stats import format_ci
from benchmarks.common.verdicts import DISAGREES
from benchmarks.hexapod.analysis import (
    ABOUT_5000,
    LEARNERS,
    MUCH,
    references_by_variant,
    cells,
    env_label,
    judge_cell,
    measure_run,
    run_groups,
    split_records,
)
from benchmarks.hexapod.criteria import COMPARABLE_SHARE, HOLD_STEPS, steps_summary
from benchmarks.hexapod.figures import LEARNER_LABELS, figure_five, sensitivity_maps
from benchmarks.hexapod.protocol import OLD_SETTINGS, SCALES, SIMULATOR_VARIANTS, choose_rules
from benchmarks.hexapod.rollouts import GAIT_TABLE, roll_out, table_policy
from benchmarks.hexapod.rule import REWARD_UNIT, Setting, q_init_for, setting_label
from sb3_traces.sweep.grid import canonical_json

STYLES = {
    "gait": {"color": "black", "linestyle": "--"},
    "best_box": {"color": "tab:green", "linestyle": ":"},
    "random": {"color": "grey", "linestyle": ":"},
    "ctrace": {"color": "tab:blue", "linestyle": "-.", "linewidth": 1.0},
    "qlearning": {"color": "tab:red", "linestyle": "-.", "linewidth": 1.0},
    "matched": {"color": "tab:purple", "linestyle": "-.", "linewidth": 1.0},
}


#: what a setting's symbols mean, wherever a report shows one
SETTING_SYMBOLS = (f"m the initial Q as a multiple of r / (1 - γ), r = {REWARD_UNIT:g} mickeys the gait's reward per "
                   "step; T the Boltzmann temperature in mickeys; γ the discount")


def setting_text(setting: Setting) -> str:
    """``m 1 (q_init 620), T 30 (0.48 r), γ 0.9``."""
    multiple, temperature, gamma = setting
    return (f"m {multiple:g} (q_init {q_init_for(multiple, gamma):,.0f}), T {temperature:g} "
            f"({temperature / REWARD_UNIT:.2g} r), γ {gamma:g}")


def gait_facts(steps: int = 20_000, seed: int = 0) -> dict[str, float]:
    """What the simulator's notes state about the gait, measured: the lateral penalty's cost and
    how its mid-stroke alphas fall on either side of the 0 bin edge."""
    trajectory = roll_out(table_policy(GAIT_TABLE), steps, seed)
    alphas = trajectory.joints[:, [0, 2]].ravel()
    mid = alphas[np.abs(alphas) < 0.5]
    return {"forward": float(trajectory.forward.mean()), "reward": float(trajectory.rewards.mean()),
            "lateral_cost": 1.0 - float(trajectory.rewards.mean() / trajectory.forward.mean()),
            "mid_share_above_edge": float((mid >= 0.0).mean()),
            "boxes": int(np.unique(trajectory.boxes[1000:]).size)}


def _measures(group, by_variant):
    return [measure_run(record, by_variant) for record in group]


def _ci_or_dash(values: list[float]) -> str:
    return format_ci(values, 0) if values else "-"


def _row(label: str, measures) -> list[str]:
    return [label, format_ci([m.first_hour for m in measures], 0), format_ci([m.online for m in measures], 0),
            _ci_or_dash([m.greedy_5000 for m in measures if m.greedy_5000 is not None]),
            format_ci([m.greedy_final for m in measures], 0), f"{np.mean([m.non_policy_share for m in measures]):.1%}",
            steps_summary([m.online_step for m in measures]), steps_summary([m.greedy_step for m in measures]),
            steps_summary([m.comparable for m in measures])]


RESULT_HEADER = ["learner, setting, protocol", "on-line, first 10,000", "on-line, whole run", "greedy at 5,000",
                 "greedy at the end", "non-policy actions, last log window (≤ 1,000 steps)", "on-line level held (runs, median step)",
                 "greedy level (runs, median step)", "comparable (runs, median step)"]


def named_settings(rules) -> list[tuple[str, dict[str, Setting]]]:
    """``(title, {learner: setting})`` of the per-learner rule, the shared rule and the old settings."""
    return [("rule", rules["per_learner"]), ("shared", {n: rules["shared"] for n in LEARNERS}),
            ("old (q_init 0)", OLD_SETTINGS)]


def rule_rows(groups, by_variant, rules) -> list[list[str]]:
    """The learners at the named settings under every protocol they were run with."""
    rows = []
    for title, chosen in named_settings(rules):
        for protocol, group_cells in groups.items():
            for name in LEARNERS:
                group = group_cells.get((name, tuple(chosen[name])))
                if group:
                    label = f"{LEARNER_LABELS[name]}, {title}: {setting_label(tuple(chosen[name]))}, {protocol}"
                    rows.append(_row(label, _measures(group, by_variant)))
    return rows


def claims_rows(groups, by_variant, rules) -> list[list[str]]:
    """The three claims at each named pair of settings, under every protocol run with both."""
    rows = []
    for title, chosen in named_settings(rules):
        for protocol, group_cells in groups.items():
            ctrace_group = group_cells.get(("ctrace", tuple(chosen["ctrace"])))
            qlearning_group = group_cells.get(("qlearning", tuple(chosen["qlearning"])))
            if not ctrace_group or not qlearning_group:
                continue
            ctrace, qlearning = _measures(ctrace_group, by_variant), _measures(qlearning_group, by_variant)
            gait = by_variant[env_label(ctrace_group[0])].gait
            claims, reverse = judge_cell(ctrace, qlearning, gait), judge_cell(qlearning, ctrace, gait)
            faster, less = claims.faster, claims.less_successful
            where = f"{title}, {protocol}"
            rows += [
                [where, "C-Trace learns faster than QL (on-line, first 10,000 steps)", _signed(faster), claims.faster_verdict],
                [where, f"C-Trace comparable to the gait in about 5,000 steps (half the runs by {ABOUT_5000:,})",
                 f"C-Trace {claims.comparable}; QL {reverse.comparable}", claims.comparable_verdict],
                [where, f"QL much less successful (on-line, whole run; much = {MUCH:.0%} of the gait)",
                 f"{_signed(less)}; 10 % of the gait {MUCH * gait:,.0f}", claims.less_verdict],
            ]
    return rows


CLAIMS = ("faster", "5,000", "much less")


def grid_settings_run(grid_cells) -> list[Setting]:
    """The grid's settings run with both learners, in (q_init multiple, T, gamma) order."""
    return sorted({s for (_, s) in grid_cells if all((n, s) in grid_cells for n in LEARNERS)})


def _signed(interval) -> str:
    """``"+1,159 [454 to 1,864]"``: a difference of forward mickeys and its 95 % interval."""
    return f"{interval.estimate:+,.0f} [{interval.low:+,.0f} to {interval.high:+,.0f}]"


def sensitivity(grid_cells, by_variant, variant: str = "{}") -> tuple[list[list[str]], dict[str, dict[str, list[int]]]]:
    """Every cell of the grid: both learners, the claims; and the claims' counts per axis value
    (``counts["all"]`` over every cell). ``variant``: the simulator variant's :func:`env_label`."""
    gait = by_variant[variant].gait
    rows, counts = [], {}
    for setting in grid_settings_run(grid_cells):
        m, t, g = setting
        ctrace = _measures(grid_cells[("ctrace", setting)], by_variant)
        qlearning = _measures(grid_cells[("qlearning", setting)], by_variant)
        claims, reverse = judge_cell(ctrace, qlearning, gait), judge_cell(qlearning, ctrace, gait)
        rows.append([f"{m:g}", f"{q_init_for(m, g):,.0f}", f"{t:g} ({t / REWARD_UNIT:.2g})", f"{g:g}",
                     f"{np.mean([x.online for x in ctrace]):,.0f} / {np.mean([x.greedy_final for x in ctrace]):,.0f}",
                     f"{np.mean([x.online for x in qlearning]):,.0f} / {np.mean([x.greedy_final for x in qlearning]):,.0f}",
                     f"{_signed(claims.faster)}: {claims.faster_verdict}",
                     f"{claims.comparable.split()[0]} / {reverse.comparable.split()[0]}: {claims.comparable_verdict}",
                     f"{claims.less_successful.estimate:+,.0f}: {claims.less_verdict}"])
        for label in (f"m = {m:g}", f"T = {t:g}", f"γ = {g:g}", "all"):
            for claim, outcome in zip(CLAIMS, (claims.faster_verdict, claims.comparable_verdict,
                                               claims.less_verdict)):
                cell = counts.setdefault(label, {}).setdefault(claim, [0, 0, 0])
                cell[0] += outcome == "agrees"
                cell[1] += outcome == DISAGREES
                cell[2] += 1
    return rows, counts


SENSITIVITY_HEADER = ["m", "q_init", "T (/ 62)", "γ", "C-Trace", "QL", "faster (first 10,000)", "comparable by 7,500",
                      "much less (whole run)"]
COUNT_HEADER = ["axis value", "C-Trace faster (agrees / disagrees / cells)", "about 5,000 steps (agrees / cells)",
                "QL much less successful (agrees / disagrees / cells)"]


def variant_sensitivity_lines(groups, by_variant) -> list[str]:
    """The sensitivity tables of each simulator variant's smaller grid."""
    lines = []
    for name, env in SIMULATOR_VARIANTS.items():
        if name not in groups or not grid_settings_run(groups[name]):
            continue
        rows, counts = sensitivity(groups[name], by_variant, canonical_json(env))
        lines += [f"### The {name} variant (`{env}`), the same claims over its grid", "",
                  f"References on this variant: gait {by_variant[canonical_json(env)].gait:,.0f}; the comparable "
                  "threshold uses them.", "", markdown_table(SENSITIVITY_HEADER, rows), "",
                  markdown_table(COUNT_HEADER, count_rows(counts)), ""]
    return lines


def count_rows(counts) -> list[list[str]]:
    def both(c):
        return f"{c[0]} / {c[1]} / {c[2]}"

    def order(label: str) -> tuple[int, float]:
        axis, _, value = label.partition(" = ")
        return ("m", "T", "γ", "all").index(axis), float(value or 0)

    return [[label, both(c["faster"]), f"{c['5,000'][0]} / {c['5,000'][2]}", both(c["much less"])]
            for label, c in sorted(counts.items(), key=lambda item: order(item[0]))]


def markov_rows(markov_records) -> list[list[str]]:
    """The non-Markov measure per behaviour (means over seeds)."""
    rows = []
    groups: dict[str, list[dict]] = {}
    for record in markov_records:
        settings = record["key"]["settings"]
        if record["key"]["domain"] == "NonMarkov-v0":
            label = "the paper's non-Markov problem, random actions"
        elif settings["behaviour"] == "random":
            label = "hexapod, random actions"
        else:
            label = f"hexapod, gait under Boltzmann T {settings['temperature']:g}, γ {settings['gamma']:g}"
        if settings.get("env"):
            label += ", " + _variant_name(settings["env"])
        groups.setdefault(label, []).append(record["result"])

    def mean(results, *path):
        values = []
        for result in results:
            for part in path:
                result = result[part]
            values.append(result)
        return float(np.mean(values))

    for label, results in groups.items():
        if "nonmarkov_problem" in results[0]:
            rows.append([label, "-", "-", f"{mean(results, 'nonmarkov_problem', 'reward', 'corrected'):.3f}",
                         f"{mean(results, 'nonmarkov_problem', 'return', 'corrected'):.3f}", "-", "-", "-"])
            continue
        rows.append([label,
                     f"{mean(results, 'previous_box', 'next_box', 'entropy_bits'):.2f}",
                     f"{mean(results, 'previous_box', 'next_box', 'share'):.3f}",
                     f"{mean(results, 'previous_box', 'reward', 'corrected'):.3f}",
                     f"{mean(results, 'previous_box', 'return', 'corrected'):.3f}",
                     f"{mean(results, 'position_in_box', 'next_box', 'share'):.3f}",
                     f"{mean(results, 'position_in_box', 'reward', 'corrected'):.3f}",
                     f"{mean(results, 'position_in_box', 'return', 'corrected'):.3f}"])
    return rows


def deep_rows(deep_records) -> list[list[str]]:
    names = list(dict.fromkeys(r["key"]["algorithm"] for r in deep_records))
    rows = []
    for name in names:
        results = [r["result"] for r in deep_records if r["key"]["algorithm"] == name]
        rows.append([name, str(len(results)), format_ci([r["online_mean"] for r in results], 0),
                     format_ci([float(np.mean(r["curve"][-10:])) for r in results], 0),
                     format_ci([r["greedy_eval"] for r in results], 0)])
    return rows


def figure_panels(stages, references, rules) -> list[dict]:
    grid = cells(stages["grid"])
    panels = []
    for title, chosen in (("each learner at its rule setting", rules["per_learner"]),
                          ("both at the shared setting", {n: rules["shared"] for n in LEARNERS}),
                          ("the old settings (q_init 0, each its own T)", OLD_SETTINGS)):
        curves, lines = {}, [("deterministic gait", references.gait, STYLES["gait"])]
        if references.best_box is not None:
            lines.append(("best box policy found", references.best_box, STYLES["best_box"]))
        explorations = {name: tuple(chosen[name])[1:] for name in LEARNERS}
        shared = len(set(explorations.values())) == 1
        for name in LEARNERS:
            runs = grid.get((name, tuple(chosen[name])), [])
            if runs:  # the old settings are outside a small grid
                curves[name] = [r["result"]["curve"] for r in runs]
        for exploration in dict.fromkeys(explorations.values()):
            matched = references.matched.get(exploration)
            owner = next(n for n in LEARNERS if explorations[n] == exploration)
            if matched is not None:
                lines.append((f"gait under T {exploration[0]:g}, γ {exploration[1]:g}", matched,
                              STYLES["matched"] if shared else STYLES[owner]))
        lines.append(("random actions", references.random, STYLES["random"]))
        labels = "; ".join(f"{LEARNER_LABELS[n]} {setting_label(tuple(chosen[n]))}" for n in LEARNERS)
        if curves:
            panels.append({"title": f"{title}: {labels}", "curves": curves, "lines": lines})
    return panels


def write_report(records: list[dict[str, Any]], rules: dict[str, Any], best: dict[str, Any], scale: str,
                 out: Path) -> str:
    config = SCALES[scale]
    stages = split_records(records)
    by_variant = references_by_variant(stages["reference"])
    references = by_variant["{}"]
    grid_cells = cells(stages["grid"])
    steps = config["steps"]
    figure_five(figure_panels(stages, references, rules), out / "forward_mickeys.png",
                config["figure_steps"])
    for kind, metric, file in (("on-line, whole run", lambda m: m.online, "sensitivity_online.png"),
                               ("greedy at the end", lambda m: m.greedy_final, "sensitivity_greedy.png")):
        values = {name: {s: float(np.mean([metric(measure_run(r, by_variant)) for r in group]))
                         for (n, s), group in grid_cells.items() if n == name} for name in LEARNERS}
        sensitivity_maps(values, config["q_multiples"], config["temperatures"], config["gammas"], out / file,
                         f"Forward mickeys per 100 steps, {kind} (mean of {len(config['seeds'])} seeds)", references.gait)
    facts = gait_facts(min(steps, 20_000))
    sensitivity_table, counts = sensitivity(grid_cells, by_variant)
    groups = run_groups(stages, SIMULATOR_VARIANTS)
    variant_rows = []
    for name, env in SIMULATOR_VARIANTS.items():
        refs = by_variant.get(canonical_json(env))
        if refs is not None:
            matched = ", ".join(f"T {t:g}, γ {g:g}: {v:,.0f}" for (t, g), v in refs.matched.items())
            variant_rows.append([name, f"`{env}`", f"{refs.gait:,.0f}", f"{refs.random:,.0f}", matched])
    matched_rows = [[f"{t:g} ({t / REWARD_UNIT:.2g})", *[f"{references.matched[(float(t), float(g))]:,.0f}"
                                                          for g in config["gammas"]]] for t in config["temperatures"]]
    tuning_rows = []
    for name in LEARNERS:
        ranked = sorted(rules["scores"][name].items(), key=lambda item: -item[1])
        for setting, score in ranked[:5]:
            tuning_rows.append([LEARNER_LABELS[name], setting_text(setting), f"{score:,.0f}",
                                f"{rules['scores'][name].get(setting, np.nan) / max(rules['scores'][name].values()):.0%}",
                                f"{rules['scores'][_other(name)].get(setting, np.nan):,.0f}"])
    seeds = _span(r["key"]["seed"] for r in stages["grid"])
    tuning_seeds = _span(r["key"]["seed"] for r in stages["tuning"])
    lines = [
        f"# Hexapod learning to walk ({scale} scale)",
        "",
        f"C-Trace and 1-step Q-learning on `Hexapod-v0` (1,024 boxes), {steps:,} steps per run, **continuing** as the "
        "paper's robot walked (the registered 1,000-step TimeLimit removed with `gym.make(..., max_episode_steps=-1)`: "
        "gymnasium keeps the limit for `max_episode_steps=None`); the truncated protocol is a labelled variant. "
        f"Learning factor {0.5}, Boltzmann exploration; q_init, T and gamma by the rule below. Reported seeds "
        f"{seeds}, tuning seeds {tuning_seeds}. Values: nett forward mickeys per 100 "
        "steps, mean ± 95 % Student-t half-width over seeds; on-line = during training, exploration included; greedy = "
        "the table's greedy policy run for 1,000 steps (no exploration, no learning) at checkpoints "
        f"{', '.join(f'{c:,}' for c in config['checkpoints'])}.",
        "",
        f"**Comparable to the hand-crafted gait** (our threshold): greedy at least {COMPARABLE_SHARE:.0%} of the "
        f"deterministic gait ({COMPARABLE_SHARE * references.gait:,.0f}) at a checkpoint, and on-line at least "
        f"{COMPARABLE_SHARE:.0%} of the gait under the same exploration, averaged over the {HOLD_STEPS:,} steps from the "
        "step reported; a run is comparable from the later of the two first steps. Runs of the truncated variant are "
        "held to the same (continuing) references: the resets cost the gait "
        f"{1 - references.gait_truncated / references.gait:.2%}.",
        "",
        "## References",
        "",
        markdown_table(["reference", "forward mickeys / 100 steps"], [
            ["deterministic hand-crafted gait (a box lookup table), continuing", f"{references.gait:,.0f}"],
            ["the same, truncated every 1,000 steps", f"{references.gait_truncated:,.0f}"],
            ["best box policy found (below)", "-" if references.best_box is None else f"{references.best_box:,.0f}"],
            ["random actions", f"{references.random:,.0f}"],
        ]),
        "",
        "The gait under exploration: Boltzmann at the learners' T over the gait's own values Q^gait at the learners' "
        "gamma (take the action, then follow the gait; computed in the box model estimated from the simulator, "
        "`hexapod_gait_values.py`; its values match Monte-Carlo returns of the gait within 0.5 %), no learning. "
        "T is in mickeys, in brackets relative to the gait's reward per step (~62):",
        "",
        markdown_table(["T", *[f"γ {g:g}" for g in config["gammas"]]], matched_rows),
        "",
        f"Best box policy: hill climbing over lookup tables (`hexapod_best_box.py`) from {len(best['searches'])} starts "
        "(the gait's table, then the greedy tables of the fastest grid runs): "
        + "; ".join(f"start {i}: {s['start_score']:,.0f} -> {s['score']:,.0f} ({len(s['changes'])} changes kept)"
                    for i, s in enumerate(best["searches"]))
        + f" (search scores on {len(config['hill_climb']['seeds'])} seeds x {config['hill_climb']['steps']:,} steps); "
        "the winner is evaluated afresh on the reported seeds above.",
        "",
        "Simulator variants (labelled refinements with values fixed before any run, never tuned; the learners run at the "
        "rule's settings and over a smaller grid): references on each.",
        "",
        markdown_table(["variant", "env options", "gait", "random actions", "gait under exploration"], variant_rows),
        "",
        "## The rule for q_init, T and gamma (both learners alike)",
        "",
        "Grid: q_init = m x 62 / (1 - γ) (m x the discounted value of walking at the gait's reward per step) for "
        f"m in {', '.join(f'{m:g}' for m in config['q_multiples'])}; T in "
        f"{', '.join(f'{t:g}' for t in config['temperatures'])}; γ in {', '.join(f'{g:g}' for g in config['gammas'])}. "
        "Score: the mean on-line forward mickeys per 100 steps over the whole run on the tuning seeds. "
        "**Per-learner rule** (the project's): each learner its best cell. **Shared rule**: the one cell with the best "
        "worst-case share of each learner's own best. "
        f"A setting reads \"m 1 (q_init 620), T 10 (0.16 r), γ 0.9\": {SETTING_SYMBOLS}; q_init is the initial Q "
        "itself, (0.16 r) is T as a multiple of r.",
        "",
        f"- Per-learner: C-Trace {setting_text(rules['per_learner']['ctrace'])}; QL "
        f"{setting_text(rules['per_learner']['qlearning'])}.",
        f"- Shared: {setting_text(rules['shared'])}, where each learner makes at least {rules['shared_worst']:.0%} of "
        "its best tuning score.",
        "",
        markdown_table(["learner", "setting (5 best in tuning)", "tuning score", "share of its best",
                        "the other learner there"], tuning_rows),
        "",
        "## Results at the chosen settings (reported seeds)",
        "",
        markdown_table(RESULT_HEADER, rule_rows(groups, by_variant, rules)),
        "",
        "![figure 5](forward_mickeys.png)",
        "",
        "## The paper's claims",
        "",
        markdown_table(["settings", "claim", "measured (C-Trace − QL)", "verdict"],
                       claims_rows(groups, by_variant, rules)),
        "",
        "### In every cell of the grid (the sensitivity)",
        "",
        "C-Trace and QL side by side at the same setting; each column 'on-line / greedy at the end' (means); claim "
        "columns as above ('comparable': runs comparable by 7,500 steps, C-Trace / QL).",
        "",
        markdown_table(SENSITIVITY_HEADER, sensitivity_table),
        "",
        "Cells where each claim agrees (and, for the comparisons, where it disagrees), by the value of "
        "one axis over the other two:",
        "",
        markdown_table(COUNT_HEADER, count_rows(counts)),
        "",
        *variant_sensitivity_lines(groups, by_variant),
        "![on-line sensitivity](sensitivity_online.png)",
        "",
        "![greedy sensitivity](sensitivity_greedy.png)",
        "",
        "## How non-Markov are the boxes?",
        "",
        "Within one (box, action): how much the previous (box, action) tells about the next box (conditional mutual "
        "information as a share of the next box's conditional entropy) and about the reward and the discounted return "
        "(at the behaviour's γ, 0.9 for random actions; share of their within-(box, action) variance it explains); "
        "and the same with the joints' position inside the box (4 sub-ranges per variable) in place of the previous box: what the box hides. Each share is "
        "corrected by its permutation baseline (`hexapod_markov.py`); 1 = decided by it, 0 = Markov.",
        "",
        markdown_table(["behaviour", "entropy of the next box given (box, action), bits", "next box: previous box",
                        "reward: previous box", "return: previous box", "next box: position in box", "reward: position in box",
                        "return: position in box"], markov_rows(stages["markov"])),
        "",
        "## Simulator facts behind the numbers",
        "",
        f"- The lateral penalty costs the tripod gait {facts['lateral_cost']:.1%} of its reward: it walks "
        f"{facts['forward']:.1f} mickeys a step forward but earns {facts['reward']:.1f}. Each half-cycle one tripod "
        "carries the body alone, and a tripod has two legs on one side, so its push drifts the body sideways "
        "(0.15 mm per mm, plus sway); the drift alternates and cancels over a cycle, but the reward charges "
        "|lateral| every step.",
        f"- Mid-stroke alpha sits on the 0 bin edge: of the gait's mid-stroke alphas (|alpha| < 0.5), "
        f"{facts['mid_share_above_edge']:.0%} fall at or above 0, so each mid-stroke phase splits into two boxes "
        f"(the gait visits {facts['boxes']} boxes).",
        "",
        "## SB3 deep baselines (kept from their committed runs)",
        "",
        "`HexapodContinuous-v0`, truncated protocol, SB3 defaults (`deep_baselines.py`), the same step budget; not "
        "rerun (the tie rule concerns the tabular learners only).",
        "",
        markdown_table(["algorithm", "runs", "on-line, whole run", "on-line, last 1,000", "greedy, 1,000 steps after"],
                       deep_rows(stages.get("deep", []))),
        "",
        f"Command: `python -m benchmarks.hexapod --scale {scale}`; raw results: `references.jsonl`, `tuning.jsonl`, "
        "`grid.jsonl`, `variants.jsonl`, `markov.jsonl`, `deep_baselines.jsonl`, `best_box.json`.",
        "",
    ]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


def _variant_name(env: dict[str, Any]) -> str:
    return next(name for name, options in SIMULATOR_VARIANTS.items() if options == env)


def _span(values) -> str:
    """``"0-9"`` (or ``"100"`` for one value)."""
    ordered = sorted(set(values))
    return f"{ordered[0]}" if len(ordered) == 1 else f"{ordered[0]}-{ordered[-1]}"


def _other(name: str) -> str:
    return LEARNERS[1 - LEARNERS.index(name)]


def summary(records: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """``REPORT.md``'s hexapod section and its rows of the claims table (``reproduce.py``)."""
    stages = split_records(records)
    rules = choose_rules(stages["tuning"])
    by_variant = references_by_variant(stages["reference"])
    references = by_variant["{}"]
    groups = run_groups(stages, SIMULATOR_VARIANTS)
    _, counts = sensitivity(groups["continuing"], by_variant)
    every = counts["all"]
    seeds = _span(r["key"]["seed"] for r in stages["grid"])
    steps = stages["grid"][0]["key"]["settings"]["steps"]
    lines = [
        "## 3. Hexapod learning to walk (simulated)",
        "",
        f"{steps:,} steps per run, continuing (no resets, as the paper's robot), seeds {seeds}; nett forward mickeys "
        f"per 100 steps. q_init, T and gamma by one rule for both learners, chosen on tuning seeds from a grid of "
        f"{every['faster'][2]} cells that is also run on the reported seeds (the sensitivity). References: the "
        f"hand-crafted gait {references.gait:,.0f}, the gait under the learners' exploration (table in the report), "
        f"the best box policy found {references.best_box or float('nan'):,.0f}, random actions {references.random:,.0f}. "
        f"Comparable = greedy >= {COMPARABLE_SHARE:.0%} of the gait and on-line >= {COMPARABLE_SHARE:.0%} of the gait "
        "under the same exploration over 1,000 steps. Rule, references, every cell, the non-Markov measure and the "
        "SB3 baselines (kept): [hexapod/report.md](hexapod/report.md). "
        f"Settings read \"m 1, T 10, γ 0.9\": {SETTING_SYMBOLS}.",
        "",
        markdown_table(RESULT_HEADER, rule_rows(groups, by_variant, rules)),
        "",
        "![hexapod](hexapod/forward_mickeys.png)",
        "",
    ]
    judged = claims_rows({"continuing": groups["continuing"]}, by_variant, rules)
    spread = [f"agrees in {every['faster'][0]}/{every['faster'][2]} grid cells, disagrees in {every['faster'][1]}",
              f"agrees in {every['5,000'][0]}/{every['5,000'][2]} grid cells",
              f"agrees in {every['much less'][0]}/{every['much less'][2]} grid cells, disagrees in "
              f"{every['much less'][1]}"]
    claims = []
    for index, (where, text, measured, outcome) in enumerate(judged):
        setting = where.rsplit(",", 1)[0]
        extra = f"; {spread[index]}" if setting == "rule" else ""
        claims.append([f"Hexapod ({setting} settings): {text}", measured + extra, outcome, f"hexapod {where}"])
    return lines, claims

"""The report of the deep C-Trace benchmark: ``report.md`` and its figures, from the records alone.

``python -m benchmarks.deep_ctrace --scale paper --report-only`` rewrites it, running nothing."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from benchmarks.common.markdown import markdown_table
from benchmarks.common.worker_time import worker_seconds, worker_time
from benchmarks.deep_ctrace.analysis import (
    EPISODIC_MEASURES,
    comparison_table,
    difference_table,
    grouped,
    headline,
    measure_table,
    noise_cost_table,
    pooled_noise_table,
    seeds_text,
    suite_table,
)
from benchmarks.deep_ctrace.figures import write_curves, write_noise_figure
from benchmarks.deep_ctrace.protocol import (
    CARTPOLE,
    HEXAPOD,
    MATCHED_N,
    NOISY_CARTPOLE,
    NONMARKOV,
    RL_ZOO_PUBLISHED,
    RL_ZOO_PUBLISHED_SOURCE,
    SUITE,
)
from sb3_traces.ctrace_dqn.zoo_settings import RL_ZOO_SOURCE

#: hand-written discussion of the committed paper-scale results, appended to that report
DISCUSSION = Path(__file__).with_name("discussion.md")
#: per suite domain: decimals of its returns
SUITE_DIGITS = {domain: 1 for domain in SUITE}
OWN_SECTIONS = {
    CARTPOLE: ("CartPole-v1, first protocol (SB3 defaults; rl-zoo3 CartPole, cuts judged when acting or training)", 1, "cartpole_v1_first_protocol.png", "episode return"),
    NOISY_CARTPOLE: ("Noisy pole-and-cart (+1 per step, 500-step episodes, random starts)", 1, "noisy_cartpole_curves.png", "episode return"),
    NONMARKOV: ("Non-Markov decision problem (one-hot observation)", 3, "nonmarkov.png", "payoff per trial (100-trial blocks)"),
    HEXAPOD: ("Hexapod (continuous observation, continuing task)", 0, "hexapod.png", "forward mickeys per 100 steps"),
}


def figure_name(domain: str) -> str:
    return domain.lower().replace("-", "_") + ".png"


def interval_text(interval: Any, digits: int) -> str:
    if interval.undecided:
        return f"{interval.estimate:+.{digits}f} (no interval: {interval.undecided})"
    return f"{interval.estimate:+.{digits}f} ± {(interval.high - interval.low) / 2:.{digits}f}"


def mean_text(interval: Any, digits: int) -> str:
    if interval.undecided:
        return f"{interval.estimate:.{digits}f}"
    return f"{interval.estimate:.{digits}f} ± {(interval.high - interval.low) / 2:.{digits}f}"


def seed_counts(groups: dict[tuple, list[dict[str, Any]]], names: list[str | None]) -> str:
    """The seed count of the learners ``names`` that ran: one number when they share it."""
    counts = {name: len(groups[(None, name)]) for name in names if (None, name) in groups}
    if len(set(counts.values())) == 1:
        return str(next(iter(counts.values())))
    return ", ".join(f"{name} {count}" for name, count in counts.items())


def answer_table(records: list[dict[str, Any]], field: str) -> str:
    """Per suite domain: rl-zoo3's published score, CTraceDQN, DQN and the best n-step DQN on
    ``field`` (where they ran), and the verdicts on "CTraceDQN ahead" of each."""
    rows = []
    for domain in SUITE:
        groups = grouped(records, domain, tuned=True)
        answer = headline(groups, field) if groups else None
        if answer is None:
            continue
        digits = SUITE_DIGITS[domain]
        published = RL_ZOO_PUBLISHED[domain]
        row = [domain, seed_counts(groups, ["CTraceDQN", "DQN", answer["best"]]),
               f"{published[0]:.1f} ± {published[1]:.1f} (1 run)" if field == "greedy_mean" else "-",
               mean_text(answer["ctrace"], digits)]
        for name in ("vs_dqn", "vs_best"):
            if name in answer:
                label = f"{answer['best']}: " if name == "vs_best" else ""
                row += [f"{label}{mean_text(answer[name]['mean'], digits)}",
                        f"{interval_text(answer[name]['difference'], digits)}: {answer[name]['verdict']}"]
            else:
                row += ["not run", "-"]
        rows.append(row)
    header = ["domain", "seeds", "rl-zoo3's published DQN (greedy, mean ± std over episodes)", "CTraceDQN", "DQN",
              "CTraceDQN − DQN: ahead?", "best n-step DQN", "CTraceDQN − best n-step DQN: ahead?"]
    return markdown_table(header, rows) if rows else ""


def repeated_runs(records: list[dict[str, Any]]) -> tuple[int, int]:
    """How many of the suite's CartPole-v1 runs repeat, field for field, the first protocol's run of
    the same learner and seed at the same settings (rl-zoo3's CartPole-v1 entry, recorded on an
    earlier library stack): (identical, compared)."""
    earlier = {(r["key"]["algorithm"], r["key"]["seed"]): r["result"] for r in records
               if r["key"]["domain"] == CARTPOLE and r["key"]["settings"]["hyper"] == "zoo"
               and not r["key"]["settings"]["kwargs"].get("cut_rule")}
    same = compared = 0
    for record in records:
        key = record["key"]
        before = earlier.get((key["algorithm"], key["seed"]))
        if key["domain"] != CARTPOLE or key["settings"]["hyper"] != "tuned" or key["settings"]["kwargs"].get("n_steps") or before is None:
            continue
        compared += 1
        same += all(record["result"][field] == value for field, value in before.items() if field != "cpu_s")
    return same, compared


def suite_sections(records: list[dict[str, Any]], out: Path) -> list[str]:
    lines = []
    for domain in SUITE:
        groups = grouped(records, domain, tuned=True)
        if not groups:
            continue
        digits = SUITE_DIGITS[domain]
        runs = [record for group in groups.values() for record in group]
        steps = runs[0]["key"]["settings"]["steps"]
        published = RL_ZOO_PUBLISHED[domain]
        reloaded = [r["result"]["reloaded_acts_the_same"] for g in groups.values() for r in g]
        lines += [f"## {domain}", "",
                  f"rl-zoo3's tuned DQN settings for {domain} ({steps:,} steps; the settings are in every record's "
                  f"key); seeds {seeds_text(runs)}. rl-zoo3's published DQN score: {published[0]:.1f} ± "
                  f"{published[1]:.1f} (one trained agent, std over its evaluation episodes).", "",
                  suite_table(groups, digits), "", comparison_table(groups, digits), "",
                  f"Saved, loaded and checked to act the same on the evaluation observations: {sum(reloaded)}/{len(reloaded)} models.", ""]
        write_curves(groups, steps, f"{domain} at rl-zoo3's tuned DQN settings: on-line learning curves", "episode return",
                     out / figure_name(domain), reference=(f"rl-zoo3's published DQN (1 run): {published[0]:g}", published[0]))
        lines += [f"![{domain}]({figure_name(domain)})", ""]
    return lines


def on_todays_stack(record: dict[str, Any]) -> bool:
    """Whether a run kept its library versions (every run since the first protocol's does)."""
    return "determinism" in record["result"]


def stack_text(groups: dict[tuple, list[dict[str, Any]]]) -> str:
    """Which learners' runs were recorded on today's library stack, where the others' were not."""
    today = [name for (_, name), group in groups.items() if all(map(on_todays_stack, group))]
    if not today or len(today) == len({name for _, name in groups}):
        return ""
    return (f" The runs of {', '.join(today)} were made on today's library stack (their versions are in each "
            "result), the others on the first protocol's earlier one.")


def own_sections(records: list[dict[str, Any]], out: Path) -> list[str]:
    lines = []
    for domain, (title, digits, figure, ylabel) in OWN_SECTIONS.items():
        groups = grouped(records, domain, tuned=False)
        if not groups:
            continue
        steps = next(g[0]["key"]["settings"]["steps"] for g in groups.values())
        seeds = seeds_text([r for g in groups.values() for r in g])
        lines += [f"### {title}", "", f"{steps:,} training steps per run; seeds {seeds} (the seeds column gives "
                  "each row's count)." + stack_text(groups), "", measure_table(groups, domain, digits), "",
                  difference_table(groups, domain, digits), ""]
        if domain == NOISY_CARTPOLE:
            lines += ["Over every noisy cell at once (4 and 8 %, both models), paired by cell and seed. 'Lost to "
                      "noise': the noiseless run's greedy return minus the noisy cell's, same seed; the pairs are "
                      "the seeds with noisy runs only.", "", pooled_noise_table(records, digits), "",
                      "The greedy return lost to noise over every seed: the noiseless runs are the CartPole-v1 "
                      "runs of the same learner (the noiseless cell is CartPole-v1 step for step, and its runs "
                      "repeat them exactly), the noisy ones every run of the four noisy cells.", "",
                      noise_cost_table(records, digits), ""]
            write_noise_figure(groups, out / "noisy_cartpole_noise.png")
            lines += ["![greedy return against noise](noisy_cartpole_noise.png)", ""]
            top_level = max(where[1] for where, _ in groups)
            groups = {k: v for k, v in groups.items() if k[0][1] == top_level and k[0][0] == "normalised"}
            title = f"Noisy pole-and-cart, normalised noise {100 * top_level:g} %"
        write_curves(groups, steps, f"{title}: on-line learning curves", ylabel, out / figure)
        lines += [f"![{domain}]({figure})", ""]
    return lines


def write_report(records: list[dict[str, Any]], scale: str, out: Path) -> str:
    """Write ``report.md`` and its figures into ``out``; return the text."""
    cpu_hours = sum(r["result"]["cpu_s"] for r in records) / 3600
    suite = [r for r in records if r["key"]["settings"]["hyper"] == "tuned"]
    suite_cpu = sum(r["result"]["cpu_s"] for r in suite) / 3600
    earlier = [r for r in records if not on_todays_stack(r)]
    same, compared = repeated_runs(records)
    lines = [
        f"# C-Trace with a neural network against DQN and n-step DQN ({scale} scale)",
        "",
        "`CTraceDQN` is SB3's DQN (same Q-network, optimiser, replay buffer sampling, exploration, target "
        "network) whose regression target is C-Trace's corrected truncated return (cut before a non-policy "
        "action) instead of the 1-step target; `DQN n=k` is SB3's own `DQN(n_steps=k)` (k rewards whatever the "
        "actions were, then a bootstrap); `PTraceDQN` regresses on pure returns only (see `docs/deep_ctrace.md`). "
        "On each domain every learner has the same network, optimiser, buffer, exploration and step budget: "
        f"rl-zoo3's tuned DQN settings for that domain ({RL_ZOO_SOURCE}), not re-tuned for any learner. "
        "The n matched to CTraceDQN is its mean sampled segment at the end of its runs at the same "
        "settings, fixed before the matched n-step runs ("
        + "; ".join(f"{domain}: {matched.n}, from {matched.source}" for domain, matched in MATCHED_N.items())
        + "; each domain's table gives this protocol's own mean).",
        "",
        "Measures: greedy return over 20 evaluation episodes after training; on-line return (the training "
        "episodes', exploration included); area under the learning curve (each training step scored with "
        "the return of its episode, averaged over the steps of the finished episodes); CPU and wall-clock "
        "seconds per run. Intervals: two-sided Student-t 95 % over seeds; differences: Welch. Verdicts, by "
        "the one rule of every report here, on the claim 'A is ahead of B': **agrees** when the interval of "
        "the difference lies above 0, **disagrees** when below, **not separable** when it holds 0, **cannot "
        "be judged** when the runs cannot decide (every run of both scored the same, or too few seeds). "
        "The 'best n-step DQN' of a measure is the one with the highest mean on it, chosen on the same runs "
        "(which favours the baseline).",
        "",
        f"rl-zoo3's published DQN scores ({RL_ZOO_PUBLISHED_SOURCE}) are one trained agent each; their ± is "
        "the spread over that agent's evaluation episodes, not over runs, so they are a reference point, not "
        "an interval to compare with.",
        "",
        f"Cost: {len(records)} runs, {cpu_hours:.2f} CPU-hours ({worker_time(worker_seconds(records))} of "
        f"wall-clock on a shared 2-core machine); the suite at rl-zoo3's tuned settings: {len(suite)} runs, "
        f"{suite_cpu:.2f} CPU-hours ({worker_time(worker_seconds(suite))}). Command: `python -m benchmarks.deep_ctrace --scale {scale}`; the larger grid (every "
        "learner on every suite domain, 10 seeds): `--scale full`. Raw results: `results.jsonl`.",
        "",
        "Determinism: every run sets torch to one intra-op thread and deterministic algorithms and records "
        "that, with the torch, SB3, numpy and gymnasium versions and the machine type, in its result. A run "
        "repeats bit for bit on the same machine with the same library versions (a test checks it, in one "
        "process and in two); on another machine it need not, since the network's float sums depend on the "
        "CPU's vector instructions. The tabular learners' runs repeat everywhere.",
        "",
    ]
    if earlier:
        lines += [f"The first protocol's {len(earlier)} runs (CartPole-v1 at SB3's defaults and at rl-zoo3's "
                  "CartPole-v1 settings, the non-Markov problem, the noisy pole-and-cart, the hexapod; the last "
                  "section) were recorded on an earlier library stack, before the runs kept their versions: "
                  "they are reported as recorded and do not all repeat on this machine now"
                  + (f" (of the suite's CartPole-v1 runs at the same settings, {same} of {compared} repeat the "
                     "first protocol's run of the same learner and seed field for field)." if compared else "."), ""]
    for field in EPISODIC_MEASURES:
        table = answer_table(records, field)
        if table:
            lines += [f"## The answer: {EPISODIC_MEASURES[field]}", "", table, ""]
    lines += suite_sections(records, out)
    own = own_sections(records, out)
    if own:
        lines += ["## The package's own domains (rl-zoo3's CartPole-v1 settings or SB3's defaults)", "",
                  "Settings: **SB3 defaults** (with the target-network and warm-up budget rule of "
                  "`benchmarks/common/deep_baselines.py`) or **rl-zoo3 CartPole** (rl-zoo3's tuned DQN settings for "
                  "CartPole-v1, on every domain), each used by DQN and the trace learners alike.", "", *own]
    if scale == "paper" and DISCUSSION.exists():
        lines += [DISCUSSION.read_text().strip(), ""]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


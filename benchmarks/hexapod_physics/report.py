"""The physics hexapod's report: ``report.md``, its figures and GIFs, and a section for REPORT.md.

``write_report`` is called by ``run.run`` with every stage's records; ``report_section(out)``
reads the summary it saved (``summary.json``) and returns the few paragraphs REPORT.md carries.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common.markdown import markdown_table
from benchmarks.common.verdicts import mean_interval
from benchmarks.hexapod.analysis import LEARNERS
from benchmarks.hexapod.criteria import steps_summary
from benchmarks.hexapod.figures import LEARNER_LABELS, figure_five
from benchmarks.hexapod_physics.analysis import reference_levels, rule_claims, verdict_text
from benchmarks.hexapod_physics.protocol import DIAGNOSTIC_ENVS, MARKOV_ENVS, REWARD_UNIT
from benchmarks.hexapod.rollouts import GAIT_TABLE, policy_from_string
from benchmarks.hexapod.rule import REWARD_UNIT as KINEMATIC_REWARD_UNIT
from benchmarks.hexapod.rule import setting_label

CLAIMS = {"faster": "C-Trace learns faster than QL (on-line, the first 10,000 steps or the whole run if shorter)",
          "about_5000": "C-Trace comparable to the gait in about 5,000 steps (over half the runs by 7,500 or the "
                        "run's end if sooner)",
          "much_less": "QL much less successful (on-line, whole run; much = 10 % of the gait)"}
GIF_STEPS = 36
#: decimals of each claim's interval (mickeys: none; the share of runs: two)
CLAIM_DIGITS = {"about_5000": 2}


def _mean_pm(values) -> str:
    interval = mean_interval(list(values))
    if interval.undecided:
        return f"{interval.estimate:,.0f}"
    return f"{interval.estimate:,.0f} ± {(interval.high - interval.low) / 2:,.0f}"


def _relative_text(relative_temperature: float) -> str:
    """A relative temperature as the kinematic temperature it maps: ``"30/62"``."""
    return f"{relative_temperature * KINEMATIC_REWARD_UNIT:.4g}/{KINEMATIC_REWARD_UNIT:g}"


def _cell_label(cell) -> str:
    multiple, temperature, gamma = cell
    return f"m {multiple:g}, T {temperature:.1f}, γ {gamma:g} (T = {_relative_text(temperature / REWARD_UNIT)} r)"


def _greedy_at(runs: list[dict[str, Any]], step: int) -> str:
    """Mean ± half-width of the greedy evaluations at checkpoint ``step`` ("-" if not a checkpoint)."""
    values = [r["greedy_by_step"][step] for r in runs if step in r["greedy_by_step"]]
    return _mean_pm(values) if values else "-"


def _tuning_text(config: dict[str, Any]) -> str:
    """``"tuning seed 100"`` or ``"tuning seeds 100-104"``."""
    seeds = list(config["tuning_seeds"])
    return f"tuning seed {seeds[0]}" if len(seeds) == 1 else f"tuning seeds {seeds[0]}-{seeds[-1]}"


def seeds_text(records: list[dict[str, Any]], planned) -> str:
    """``"0-9"``, or ``"0-5 (of the planned 0-9; the rest not run yet)"`` for a stage stopped part-way."""
    done, planned = sorted({int(r["key"]["seed"]) for r in records}), list(planned)
    text = f"{min(planned)}-{max(planned)}"
    if done == planned or not records:
        return text
    shown = f"{done[0]}-{done[-1]}" if done == list(range(done[0], done[-1] + 1)) else ", ".join(map(str, done))
    return f"{shown} (of the planned {text}; the rest not run yet)"


def stage_steps(stage: str, records: list[dict[str, Any]]) -> int:
    """Env steps the stage's runs took (learning, greedy checkpoints of 1,000 steps, model data)."""
    total = 0
    for record in records:
        settings = record["key"]["settings"]
        total += settings.get("steps", 0) + 1_000 * len(settings.get("checkpoints", ()))
        if stage == "markov" and settings.get("behaviour") != "random":
            total += 2 * settings.get("model_steps", 0)
    return total


def markov_rows(markov: list[dict[str, Any]]) -> list[list[str]]:
    """One row per (env, behaviour): the shares the history explains, previous box and position."""
    rows = []
    order = [*MARKOV_ENVS, *DIAGNOSTIC_ENVS]
    for record in sorted(markov, key=lambda r: (order.index(r["key"]["settings"]["env_label"]),
                                                r["key"]["settings"]["behaviour"])):
        settings, result = record["key"]["settings"], record["result"]
        behaviour = ("random actions" if settings["behaviour"] == "random"
                     else f"gait under Boltzmann, T = {settings['relative_temperature']:g} r")
        previous, position = result["previous_box"], result["position_in_box"]
        rows.append([settings["env_label"], behaviour, f"{settings['steps']:,}",
                     f"{previous['next_box']['share']:.3f}", f"{previous['reward']['corrected']:.3f}",
                     f"{previous['return']['corrected']:.3f}", f"{position['return']['corrected']:.3f}"])
    return rows


MARKOV_HEADER = ["robot", "behaviour", "steps", "next box: share of H(S'|box, action) the previous (box, action) "
                 "explains", "reward: variance share (previous)", "return: variance share (previous)",
                 "return: variance share (position inside the box)"]


def _share(markov: list[dict[str, Any]], label: str, behaviour: str, measure: str) -> float | None:
    for record in markov:
        settings = record["key"]["settings"]
        if settings["env_label"] == label and settings["behaviour"] == behaviour:
            previous = record["result"]["previous_box"]
            return previous["next_box"]["share"] if measure == "next_box" else previous[measure]["corrected"]
    return None


#: below this share of the return's variance explained by the history, the boxes are "nearly Markov"
NEARLY_MARKOV = 0.05


def markov_reading(markov: list[dict[str, Any]], out: Path) -> str:
    """What the history-dependence table says about the physics robot, in numbers."""
    def both(label: str, measure: str) -> str:
        values = [_share(markov, label, b, measure) for b in ("random", "gait_boltzmann")]
        return " and ".join("-" if v is None else f"{v:.3f}" for v in values)

    physics = [_share(markov, "HexapodPhysics-v0", b, "return") for b in ("random", "gait_boltzmann")]
    nearly = all(v is not None and v < NEARLY_MARKOV for v in physics)
    verdict = ("**the physics robot is nearly Markov in its boxes, as the kinematic simulator is**, far from the "
               "non-Markov problem's 1.00" if nearly else
               "**the physics robot's boxes are history dependent** (the non-Markov problem gives 1.00)")
    text = (f"**Reading.** Within a (box, action) of `HexapodPhysics-v0` the previous (box, action) explains "
            f"{both('HexapodPhysics-v0', 'return')} of the discounted return's variance (random actions and the "
            f"gait under exploration), against {both('Hexapod-v0', 'return')} on `Hexapod-v0` and "
            f"{both('Hexapod-v0, loaded servos', 'return')} with loaded servos: {verdict}. Its next box "
            f"is decided by the (box, action) ({both('HexapodPhysics-v0', 'next_box')} of the next box's "
            "uncertainty is history), since the board's speed-limited ramp makes the commanded positions a "
            "deterministic function of the actions. Only the one-step reward depends on the past "
            f"({both('HexapodPhysics-v0', 'reward')}): what the previous step left the body in changes what one "
            "step earns, not what the steps after it earn.")
    references = out / "references.json"
    if nearly and references.exists():
        lag = json.loads(references.read_text()).get("servo_lag")
        if lag:
            text += (f" The missing effect is lag that outlives a step: when the controller samples, the servos sit "
                     f"{lag['alpha_mean']:.2f} degrees (alpha) and {lag['beta_mean']:.2f} degrees (beta) from their "
                     "commands on average, against ranges 12.5 and 7.5 degrees wide. A hobby servo crosses a whole "
                     "stroke in well under the 0.36 s control period, and at some 55 mm/s the walker is quasi-static "
                     "(friction and the feet, not momentum, set where the body is), so the lags the boxes hide have "
                     "died out by the next sample.")
    diagnostic = _share(markov, "HexapodPhysics-v0, no board speed limit", "random", "return")
    if diagnostic is not None:
        text += (" The diagnostic without the board's speed limit (commands jump to their targets, the servos' "
                 f"own load-dependent motion hidden) gives {both('HexapodPhysics-v0, no board speed limit', 'return')}"
                 f" for the return and {both('HexapodPhysics-v0, no board speed limit', 'reward')} for the reward.")
    return text


def _gifs(out: Path, best_greedy: str | None) -> list[str]:
    """GIFs of the gait and of a learnt greedy policy (skipped with a note if no OpenGL)."""
    import imageio.v2 as imageio

    from sb3_traces.envs.hexapod_physics.env import HexapodPhysicsEnv

    made = []
    tables = [("gait", GAIT_TABLE)] + ([("learnt", policy_from_string(best_greedy))] if best_greedy else [])
    for name, table in tables:
        path = out / f"{name}.gif"
        env = HexapodPhysicsEnv(render_mode="rgb_array")
        obs, _ = env.reset(seed=0)
        try:
            frames = [env.render()]
        except Exception as exc:  # no off-screen OpenGL here
            return [f"(no GIFs: MuJoCo could not render off-screen here: {type(exc).__name__})"]
        for _ in range(GIF_STEPS):
            obs, *_ = env.step(int(table[obs]))
            frames.append(env.render())
        env.close()
        imageio.mimsave(path, frames, duration=1000 * env.robot.params["control_period"], loop=0)
        made.append(f"![{name}]({path.name})")
    return made


def write_report(stages: dict[str, list[dict[str, Any]]], rules: dict[str, Any], best: dict[str, Any] | None,
                 config: dict[str, Any], scale: str, out: Path) -> None:
    """``report.md``, ``curves.png``, the GIFs and ``summary.json`` in ``out``."""
    levels = reference_levels(stages["references"])
    plain = levels["plain"]
    gait = float(np.mean(plain["gait"])) if plain.get("gait") else float("nan")
    lines = [f"# Experiment 3 on the MuJoCo hexapod ({scale} scale)", "",
             "C-Trace against 1-step Q-learning on `HexapodPhysics-v0`: the kinematic hexapod's boxes, reflexes, "
             "actions and reward on a rigid-body robot (MuJoCo), whose boxes encode what the controller commanded "
             "and hide the body's motion, each leg's lag under load, contacts and slip. "
             f"Continuing runs of {config['steps']:,} steps, learning factor 0.5, Boltzmann exploration; q_init, T "
             f"and gamma by the kinematic experiment's rule on {_tuning_text(config)} ({config['tuning_steps']:,}-step runs; the kinematic rule tunes on 5 seeds "
             "of 20,000 steps, fewer and shorter here for cost) from the grid m in "
             f"{', '.join(f'{m:g}' for m in config['q_multiples'])} (q_init = m x {REWARD_UNIT:g} / (1 - γ), "
             f"{REWARD_UNIT:g} being the gait's reward per step), T in "
             f"{', '.join(_relative_text(t) for t in config['relative_temperatures'])} x {REWARD_UNIT:g} (the kinematic "
             f"grid's temperatures over its gait's {KINEMATIC_REWARD_UNIT:g} per step), γ in "
             f"{', '.join(f'{g:g}' for g in config['gammas'])}; reported seeds "
             f"{seeds_text(stages['grid'], config['seeds'])}, greedy checkpoints at {', '.join(f'{c:,}' for c in config['checkpoints'])} "
             "(1,000 steps each, no exploration, no learning). Values: nett forward mickeys per 100 steps, mean ± 95 % "
             "Student-t half-width over seeds. The model's constants were fixed from physical reasoning and the gait "
             "references before any learner ran.", ""]
    lines += ["## References", ""]
    ref_rows = [[name, _mean_pm(plain[name]), len(plain[name])] for name in ("gait", "random", "best_box")
                if plain.get(name)]
    ref_rows += [[f"gait under Boltzmann, T {t:.1f} ({_relative_text(t / REWARD_UNIT)} r), γ {g:g}", _mean_pm(v), len(v)]
                 for (t, g), v in sorted(levels["matched"].items())]
    lines += [markdown_table(["reference", "on-line mickeys / 100 steps", "seeds"], ref_rows), ""]
    if best is None:
        lines += ["Best box policy: not searched yet (the hill climb starts from the reported runs' best greedy "
                  "tables and runs after them).", ""]
    else:
        lines += [f"Best box policy: hill climbing from the gait and the two fastest learnt greedy tables "
                  f"(search score {best['score']:,.0f}); evaluated afresh above as `best_box`.", ""]
    summary: dict[str, Any] = {"scale": scale, "gait": gait, "references": {row[0]: row[1] for row in ref_rows}}
    if rules.get("per_learner"):
        lines += [f"## The rule's choice ({_tuning_text(config)})", ""]
        lines += [f"- {LEARNER_LABELS[name]}: {_cell_label(cell)}" for name, cell in rules["per_learner"].items()]
        lines += [f"- shared: {_cell_label(rules['shared'])} (worst share of a learner's best: "
                  f"{rules['shared_worst']:.2f})", ""]
        tuning_rows = [[_cell_label(cell)] + [f"{rules['scores'][name][cell]:,.0f}" for name in LEARNERS]
                       for cell in sorted(rules["scores"]["ctrace"])]
        lines += [markdown_table(["cell", "C-Trace tuning score", "QL tuning score"], tuning_rows), ""]
        summary["rules"] = {name: list(cell) for name, cell in rules["per_learner"].items()}
    judged = rule_claims(stages["grid"], levels) if plain.get("gait") and stages["grid"] else None
    if judged is not None:
        lines += ["## Results on the reported seeds (each learner at its own rule cell)", ""]
        result_rows = []
        for name in LEARNERS:
            runs = judged["runs"][name]
            result_rows.append([LEARNER_LABELS[name], _cell_label(runs[0]["cell"]),
                                _mean_pm(r["online_whole"] for r in runs), _mean_pm(r["greedy_last"] for r in runs),
                                _mean_pm(r["online_first_hour"] for r in runs), _greedy_at(runs, 5_000),
                                f"{judged['by_7500'][name]}/{len(runs)}",
                                steps_summary([r["comparable_step"] for r in runs])])
        lines += [markdown_table(["learner", "cell", "on-line (whole run)", "greedy at the end",
                                  "on-line (first 10,000 steps)", "greedy at 5,000",
                                  "comparable by 7,500", "comparable at all (runs, median step)"], result_rows), "",
                  "A run is comparable from the later of the first step its on-line level holds 90 % of the gait "
                  "under its own exploration for 1,000 steps and the first checkpoint its greedy policy walks 90 % of "
                  "the gait (`benchmarks/hexapod/criteria.py`); a run that never gets there within its "
                  f"{config['steps']:,} steps is censored, counted as not comparable by 7,500. (No share of non-policy "
                  "actions here: the runs' counters are reset by the learner's log dump every 1,000 steps, so the "
                  "records hold none.)", ""]
        lines += ["## The paper's claims (the one verdict rule on each 95 % interval)", ""]
        lines += [markdown_table(["claim", "verdict (interval)"],
                                 [[CLAIMS[c], verdict_text(judged["claims"][c], CLAIM_DIGITS.get(c, 0))]
                                  for c in CLAIMS]), ""]
        summary["claims"] = {c: verdict_text(judged["claims"][c], CLAIM_DIGITS.get(c, 0)) for c in CLAIMS}
        summary["protocol"] = (f"continuing runs of {config['steps']:,} steps, seeds "
                               f"{seeds_text(stages['grid'], config['seeds'])}, each learner at its own cell of the 48-cell grid chosen on "
                               f"{_tuning_text(config)} "
                               f"({config['tuning_steps']:,}-step runs)")
        summary["results"] = {row[0]: row[1:] for row in result_rows}
        matched_lines = [(f"gait under T {t:g}, γ {g:g}", float(np.mean(v)), {"color": "grey", "linestyle": ":"})
                         for (t, g), v in sorted(levels["matched"].items())]
        panel = {"title": "each learner at its rule cell",
                 "curves": {name: [r["result"]["curve"] for r in stages["grid"] if r["key"]["algorithm"] == name]
                            for name in LEARNERS},
                 "lines": [("gait", gait, {"color": "black", "linestyle": "--"})] + matched_lines}
        figure_five([panel], out / "curves.png", config["steps"])
        lines += ["![learning curves](curves.png)", ""]
    if stages["deep"]:
        lines += ["## SB3 baselines on `HexapodPhysicsContinuous-v0` (Box(33) proprioception, 1,000-step episodes)", ""]
        deep_rows = []
        for name in sorted({r["key"]["algorithm"] for r in stages["deep"]}):
            runs = [r["result"] for r in stages["deep"] if r["key"]["algorithm"] == name]
            deep_rows.append([name.upper(), _mean_pm(r["online_mean"] for r in runs),
                              _mean_pm(r["greedy_eval"] for r in runs), len(runs)])
        lines += [markdown_table(["algorithm", "on-line", "deterministic policy, 1,000 steps", "seeds"], deep_rows), ""]
        summary["deep"] = {row[0]: f"on-line {row[1]}, its deterministic policy {row[2]} ({row[3]} seeds)"
                           for row in deep_rows}
    else:
        lines += ["## SB3 baselines on `HexapodPhysicsContinuous-v0`", "",
                  f"Not run yet (seeds {min(config['deep_seeds'])}-{max(config['deep_seeds'])} of "
                  f"{', '.join(n.upper() for n in config['deep'])}, {config['deep_steps']:,} steps each, run last).", ""]
    if stages["markov"]:
        lines += ["## How non-Markov are the boxes?", "",
                  "The kinematic experiment's measure (`benchmarks/hexapod/markov.py`): within a (box, action), the "
                  "share of the next box's uncertainty and of the reward's and discounted return's (γ 0.9) "
                  "variance that the previous (box, action) explains, less a within-context permutation baseline; "
                  "the last column is the same share explained by where the encoded positions sit inside their box "
                  "(what the box rounds away). The paper's non-Markov decision problem gives 1.00.", "",
                  markdown_table(MARKOV_HEADER, markov_rows(stages["markov"])), "",
                  markov_reading(stages["markov"], out), ""]
        summary["markov"] = markov_rows(stages["markov"])
    cpu_path = out / "cpu_minutes.json"
    cpu = json.loads(cpu_path.read_text()) if cpu_path.exists() else {}
    cost_rows = [[stage, len(records), f"{stage_steps(stage, records):,}",
                  f"{sum(r.get('elapsed_s', 0.0) for r in records) / 60:,.1f}",
                  f"{cpu[stage]:,.1f}" if stage in cpu else "-"]
                 for stage, records in stages.items() if records]
    lines += ["## Cost", "", "Per stage: env steps (learning, the 1,000-step greedy checkpoints, the box model's "
              "data), worker-minutes (each run's wall time in its worker process, summed: two workers under "
              "`nice -n 10` on a two-core machine shared with other jobs, so above CPU time) and CPU-minutes (the "
              "experiment's processes' own CPU time over the stage, `cpu_minutes.json`, where measured).", "",
              markdown_table(["stage", "runs", "env steps", "worker-minutes", "CPU-minutes"], cost_rows), ""]
    summary["cost"] = {row[0]: {"worker_minutes": float(row[3].replace(",", "")),
                                "cpu_minutes": cpu.get(row[0])} for row in cost_rows}
    best_greedy = None
    if stages["grid"]:
        best_greedy = max(stages["grid"], key=lambda r: r["result"]["greedy"][-1])["result"]["greedy_policy"]
    lines += ["## The robot", ""] + _gifs(out, best_greedy) + [""]
    (out / "report.md").write_text("\n".join(lines))
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=str) + "\n")


def report_section(out: Path) -> str:
    """The physics hexapod's section of REPORT.md, from ``out/summary.json`` (empty if not run)."""
    path = Path(out) / "summary.json"
    if not path.exists():
        return ""
    summary = json.loads(path.read_text())
    lines = ["## Experiment 3 on the MuJoCo hexapod (`HexapodPhysics-v0`)", "",
             f"The hexapod's experiment on a rigid-body robot (MuJoCo) with the same boxes, reflexes and reward: "
             f"{summary.get('protocol', 'see the report')}. Nett forward mickeys per 100 steps, mean ± 95 % half-width "
             "over seeds. Full report: [hexapod_physics/report.md](hexapod_physics/report.md).", ""]
    if summary.get("references"):
        lines.append("- References: " + "; ".join(f"{name} {value}" for name, value in summary["references"].items())
                     + ".")
    for learner, row in summary.get("results", {}).items():
        lines.append(f"- {learner} at its rule cell ({row[0]}): on-line {row[1]} over the run ({row[3]} over the "
                     f"first 10,000 steps), greedy at the end {row[2]}; comparable to the gait by 7,500 steps in "
                     f"{row[5]} runs, at all in {row[6]}.")
    for claim, verdict in summary.get("claims", {}).items():
        lines.append(f"- {CLAIMS[claim]}: **{verdict}**.")
    if summary.get("deep"):
        lines.append("- SB3 on the Box twin: " + "; ".join(f"{k} {v}" for k, v in summary["deep"].items()) + ".")
    if summary.get("markov"):
        lines += ["", "History dependence of the boxes (share of the return's variance within a (box, action) that "
                  "the previous (box, action) explains): "
                  + "; ".join(f"{row[0]}, {row[1]}: {row[5]}" for row in summary["markov"]) + "."]
    return "\n".join(lines) + "\n"

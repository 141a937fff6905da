"""The physics hexapod's claims: each learner at its rule cell, judged by the one verdict rule."""

from benchmarks.common.verdicts import AGREES, CANNOT_BE_JUDGED, DISAGREES
from benchmarks.hexapod_physics.analysis import reference_levels, rule_claims
from benchmarks.hexapod_physics.protocol import learner_settings

GAIT = 15_000.0


def _record(name, seed, level, greedy, steps=5_000, temperature=0.16 * 143.0):
    settings = learner_settings(1.0, temperature, 0.9, steps, (2_500, steps))
    curve = [level + 10.0 * (seed % 3)] * (steps // 100)
    return {"key": {"algorithm": name, "seed": seed, "settings": settings},
            "result": {"curve": curve, "greedy": greedy, "non_policy_share": 0.1}}


def _references(temperature):
    gait = [{"key": {"algorithm": "gait", "settings": {}}, "result": {"online_mean": GAIT}}]
    matched = [{"key": {"algorithm": "gait_boltzmann", "settings": {"temperature": t, "gamma": 0.9}},
                "result": {"online_mean": 0.9 * GAIT}} for t in temperature]
    return reference_levels(gait + matched)


def test_a_clearly_faster_ctrace_agrees_and_an_early_end_cannot_confirm_about_5000_steps():
    grid = [_record("ctrace", s, 12_000.0, [GAIT, GAIT]) for s in range(5)]
    grid += [_record("qlearning", s, 6_000.0, [0.5 * GAIT, 0.5 * GAIT], temperature=0.5 * 143.0) for s in range(5)]
    judged = rule_claims(grid, _references([0.16 * 143.0, 0.5 * 143.0]))
    assert judged["claims"]["faster"].verdict == AGREES
    assert judged["claims"]["much_less"].verdict == AGREES  # 6,000 more, far above 10 % of the gait
    # on-line 12,000 < 90 % of the matched gait (12,150): never comparable; the runs end at 5,000 < 7,500
    assert judged["by_7500"] == {"ctrace": 0, "qlearning": 0}
    assert judged["claims"]["about_5000"].verdict == CANNOT_BE_JUDGED
    assert "end at 5,000 steps" in judged["claims"]["about_5000"].reason


def test_a_slower_ctrace_disagrees():
    grid = [_record("ctrace", s, 6_000.0, [0.5 * GAIT] * 2) for s in range(5)]
    grid += [_record("qlearning", s, 12_000.0, [GAIT] * 2) for s in range(5)]
    judged = rule_claims(grid, _references([0.16 * 143.0]))
    assert judged["claims"]["faster"].verdict == DISAGREES


def test_the_paper_scale_is_the_kinematic_protocol_in_this_robot_s_reward_unit():
    from benchmarks.hexapod.protocol import SCALES as KINEMATIC
    from benchmarks.hexapod_physics.protocol import REWARD_UNIT, SCALES, grid_settings

    kinematic, physics = KINEMATIC["paper"], SCALES["paper"]
    assert physics["steps"] == kinematic["steps"] == 20_000 and list(physics["seeds"]) == list(range(10))
    assert physics["checkpoints"] == kinematic["checkpoints"]
    assert physics["q_multiples"] == kinematic["q_multiples"] and physics["gammas"] == kinematic["gammas"]
    cells = grid_settings(physics, physics["tuning_steps"], (physics["tuning_steps"],))
    assert len(cells) == 48
    temperatures = sorted({cell["hyper"]["temperature"] for cell in cells})
    assert temperatures == [t / 62.0 * REWARD_UNIT for t in kinematic["temperatures"]]  # 3/62 ... 100/62 of the unit
    assert {cell["hyper"]["q_init"] for cell in cells if cell["q_init_multiple"] == 1.0 and cell["hyper"]["gamma"] == 0.9} \
        == {REWARD_UNIT / (1 - 0.9)}


def test_the_learner_stages_run_seed_by_seed_with_both_learners_side_by_side():
    from benchmarks.hexapod_physics.protocol import SCALES
    from benchmarks.hexapod_physics.run import grid_keys, tuning_keys

    config = {**SCALES["paper"], "tuning_seeds": range(100, 102)}
    tuning = tuning_keys(config)
    assert len(tuning) == 2 * 48 * 2 and [k["seed"] for k in tuning] == sorted(k["seed"] for k in tuning)
    assert [k["algorithm"] for k in tuning[:4]] == ["ctrace", "qlearning"] * 2
    assert tuning[0]["settings"] == tuning[1]["settings"] != tuning[2]["settings"]
    rules = {"per_learner": {"ctrace": (0.0, 23.0, 0.9), "qlearning": (1.0, 6.9, 0.95)}}
    grid = grid_keys(config, rules)
    assert [(k["algorithm"], k["seed"]) for k in grid[:4]] == [("ctrace", 0), ("qlearning", 0), ("ctrace", 1),
                                                                ("qlearning", 1)]
    assert grid[1]["settings"]["hyper"]["temperature"] == 6.9  # each learner's own chosen T, not round-tripped


def test_a_stage_stopped_part_way_says_which_seeds_it_has():
    from benchmarks.hexapod_physics.report import seeds_text

    records = [{"key": {"seed": s}} for s in (0, 0, 1, 2)]
    assert seeds_text(records, range(10)) == "0-2 (of the planned 0-9; the rest not run yet)"
    assert seeds_text([{"key": {"seed": s}} for s in range(10)], range(10)) == "0-9"

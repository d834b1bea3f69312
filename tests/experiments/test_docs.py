"""The results tables in README.md, docs/ and results/*.md are generated from results/*.json by
`python -m experiments.docs`; these tests fail when a committed table differs from what the JSON
renders to (run the command and commit), and pin the generator's block handling."""

from __future__ import annotations

import json
import re
from typing import Any

import pytest
from experiments.reproduce.results import headline_table, markdown_table

from experiments import docs


def test_committed_docs_and_tables_match_the_json() -> None:
    assert docs.stale() == [], "out of date: run `python -m experiments.docs` and commit the result"


def test_every_table_is_used_and_every_docs_file_has_a_block() -> None:
    used = {m["name"] for path in docs.DOCS for m in docs.BLOCK.finditer((docs.REPO / path).read_text())}
    assert used == set(docs.TABLES), f"unused: {set(docs.TABLES) - used}, unknown: {used - set(docs.TABLES)}"


def test_every_results_figure_the_docs_show_is_redrawn_by_the_command() -> None:
    shown = {
        m.group(0)
        for path in (
            "README.md",
            *sorted(p.relative_to(docs.REPO).as_posix() for p in (docs.REPO / "docs").glob("*.md")),
        )
        for m in re.finditer(r"results/[\w./-]+\.png", (docs.REPO / path).read_text())
    }
    drawn = {p.relative_to(docs.REPO).as_posix() for p in docs.figure_paths()}
    assert shown and shown <= drawn, f"shown but never redrawn: {sorted(shown - drawn)}"
    assert all((docs.REPO / p).is_file() for p in drawn)


def test_readme_headline_and_table_md_come_from_one_function() -> None:
    summary = json.loads((docs.REPO / "results" / "summary.json").read_text())
    headline = headline_table(summary)
    assert markdown_table(summary).startswith(headline)
    assert headline.strip() in (docs.REPO / "README.md").read_text()
    assert (docs.REPO / "results" / "table.md").read_text().startswith(headline)
    # The header row is written once, in results.py, not by hand in the README.
    header = next(line for line in headline.splitlines() if line.startswith("| task | GHCBC"))
    readme = (docs.REPO / "README.md").read_text()
    inside = "".join(m["body"] for m in docs.BLOCK.finditer(readme))
    assert readme.count(header) == inside.count(header) == 1


def test_blocks_are_rerendered_and_prose_is_kept() -> None:
    table = docs.TABLES["record_speed"]
    text = f"before\n\n{docs.marker(table)}\n\nstale | table\n\n<!-- /generated -->\n\nafter\n"
    out = docs.render_blocks(text, "x.md")
    assert out.startswith("before\n\n") and out.endswith("\n\nafter\n")
    assert "stale | table" not in out and table.text().strip() in out
    assert docs.render_blocks(out, "x.md") == out  # deterministic: a second run changes nothing


def test_an_unknown_block_is_an_error() -> None:
    with pytest.raises(SystemExit, match="unknown generated block 'nope'"):
        docs.render_blocks("<!-- generated:nope -->\n| a |\n<!-- /generated -->\n", "x.md")


def test_history_table_joins_each_runs_latent_readings_validation_and_paired_test() -> None:
    run = "results/history/basketball_free1_beta10_steps600"
    reading = {
        "kl_total": 4.0,
        "active_dims": 30,
        "l1_encoder_z": 0.05,
        "l1_zero_z": 0.06,
        "action_change": 0.002,
        "action_change_sampled": 0.03,
    }
    summary = {
        "basketball": {
            "ghcbc": {
                "curve": [{"step": 300, "pc_success": 10.0}, {"step": 600, "pc_success": 35.0}],
                "best_step": 600,
                "history_effect": {
                    "pc_encoder_z": 40.0,
                    "pc_zero_z": 31.0,
                    "n_episodes": 100,
                    "discordant": [12, 3],
                    "p_value": 0.035,
                },
            }
        }
    }
    files = {
        f"{run}/latent_usage_step300.json": {
            "checkpoints": [{"step": 300, "kl_total": 0.0, "active_dims": 0}]
        },
        f"{run}/latent_usage.json": {"checkpoints": [{"step": 600, **reading}]},
        f"{run}/summary.json": summary,
        f"{run}/latent_usage_seed1001.json": {
            "checkpoints": [{"step": 600, "kl_total": 1.0, "active_dims": 3}]
        },
        f"{run}/paired_z_mean_vs_zero.json": {
            "a": {"label": "z_mean", "pc_success": 38.0},
            "b": {"label": "z_zero", "pc_success": 31.0},
            "n_episodes": 100,
            "seeds": "200000..200099",
            "discordant": {"z_mean_only": 9, "z_zero_only": 2},
            "p_value": 0.0654,
        },
        "results/history/README.json": {},  # not a run's file: ignored
    }
    rows = docs.history_table(files).splitlines()[2:]
    assert rows[-1] == (
        "| basketball_free1_beta10_steps600 | z_mean vs z_zero | 200000..200099 | 38 / 31 | 100 | z_mean_only 9 / z_zero_only 2 | 0.065 |"
    )
    assert (
        rows[2] == "| basketball_free1_beta10_steps600 (seed 1001) | 600 | 1.00 (3) | – | – | – | – | – | – |"
    )
    assert rows[:2] == [
        "| basketball_free1_beta10_steps600 | 300 | 0.00 (0) | – | – | 10 | – | – | – |",
        "| basketball_free1_beta10_steps600 | 600 | 4.00 (30) | 0.0500 / 0.0600 | 0.0020 / 0.0300 | 35 | 40 / 31 (100) | 12 / 3 | 0.035 |",
    ]


def _effect(z: float, zero: float, n: int, only: list[int], p: float, seeds: int = 1) -> dict[str, Any]:
    """A history_effect record as collect writes it (experiments/reproduce/seeds.py)."""
    return {
        "pc_encoder_z": z,
        "pc_zero_z": zero,
        "n_episodes": n,
        "n_seeds": seeds,
        "discordant": only,
        "p_value": p,
    }


def test_history_table_shows_each_training_seeds_test_and_the_pooled_one() -> None:
    run = "results/history/basketball_free1_beta10_steps600"

    default = {"seed": 1000, "selected_step": 600, "history_effect": _effect(40.0, 31.0, 100, [12, 3], 0.035)}
    other = {
        "seed": 1001,
        "selected_step": 300,
        "curve": [{"step": 300, "pc_success": 25.0}, {"step": 600, "pc_success": 20.0}],
        "history_effect": _effect(30.0, 30.0, 100, [2, 2], 1.0),
    }
    entry = {
        "curve": [{"step": 300, "pc_success": 10.0}, {"step": 600, "pc_success": 35.0}],
        "best_step": 600,
        "per_seed": [default, other],
        "history_effect": _effect(35.0, 30.5, 200, [14, 5], 0.064, seeds=2),
    }
    rows = docs.history_table({f"{run}/summary.json": {"basketball": {"ghcbc": entry}}}).splitlines()[2:]
    name = "basketball_free1_beta10_steps600"
    assert rows == [
        f"| {name} | 300 | – | – | – | 10 | – | – | – |",
        f"| {name} | 600 | – | – | – | 35 | 40 / 31 (100) | 12 / 3 | 0.035 |",  # seed 1000's own
        f"| {name} (2 seeds pooled) | each seed's | – | – | – | – | 35 / 30 (200) | 14 / 5 | 0.064 |",
        f"| {name} (seed 1001) | 300 | – | – | – | 25 | 30 / 30 (100) | 2 / 2 | 1.000 |",
        f"| {name} (seed 1001) | 600 | – | – | – | 20 | – | – | – |",
    ]


def test_history_table_never_shows_another_seeds_test_on_the_default_seeds_rows() -> None:
    """Only seed 1001 has both tests, so the run's pooled effect is seed 1001's alone (n_seeds 1):
    the default seed's chosen step must show no test rather than seed 1001's."""
    run = "results/history/basketball_free1_beta10_steps600"
    effect = _effect(30.0, 20.0, 100, [12, 2], 0.013)
    other = {
        "seed": 1001,
        "selected_step": 600,
        "curve": [{"step": 600, "pc_success": 25.0}],
        "history_effect": effect,
    }
    entry = {
        "curve": [{"step": 600, "pc_success": 35.0}],
        "best_step": 600,
        "per_seed": [{"seed": 1000, "selected_step": 600}, other],
        "history_effect": effect,
    }
    rows = docs.history_table({f"{run}/summary.json": {"basketball": {"ghcbc": entry}}}).splitlines()[2:]
    name = "basketball_free1_beta10_steps600"
    assert rows == [
        f"| {name} | 600 | – | – | – | 35 | – | – | – |",
        f"| {name} (seed 1001) | 600 | – | – | – | 25 | 30 / 20 (100) | 12 / 2 | 0.013 |",
    ]


def test_augmentation_table_names_each_arm_its_trunk_norm_and_its_best_validation_checkpoint() -> None:
    def entry(curve: list[float], best: int, hours: float) -> dict[str, Any]:
        points = [{"step": 3000 * (i + 1), "pc_success": pc} for i, pc in enumerate(curve)]
        points[-1]["train_hours"] = hours
        return {"curve": points, "best": max(curve), "best_step": best, "ci95_best": [30.0, 70.0],
                "train_steps": 6000}  # fmt: skip

    summaries = {
        "results/augmentation/basketball_shift_frozen_batch_norm_steps6000/summary.json": {
            "basketball": {"ghcbc": entry([10.0, 50.0], 6000, 1.31)}
        },
        "results/augmentation/push_button_shift8/summary.json": {
            "push_button": {"act": entry([90.0, 85.0], 3000, 0.2)}
        },
        "results/augmentation/sort_none/summary.json": {  # a 15000-step run trained to step 6000 so far
            "sort": {
                "ghcbc": {**entry([0.0, 5.0], 6000, 2.0), "reproduce": "train --steps 15000 --batch-size 8"}
            }
        },
        "results/augmentation/basketball_photometric_frozen_batch_norm_free0_beta0_steps7500/summary.json": {
            "basketball": {"ghcbc": entry([0.0, 40.0], 6000, 1.1)}
        },
        "results/cameras/wrist/summary.json": {"basketball": {"ghcbc": entry([0.0, 0.0], 3000, 1.0)}},
    }
    rows = docs.augmentation_table(summaries).splitlines()[2:]
    assert rows == [
        "| basketball | ghcbc | photometric, β = 0, free nats 0 | frozen_batch_norm | 6000 | 3000: 0, 6000: 40 "
        "| 40 (30–70) @6000 | 1.10 |",
        "| basketball | ghcbc | shift | frozen_batch_norm | 6000 | 3000: 10, 6000: 50 | 50 (30–70) @6000 | 1.31 |",
        "| push_button | act | shift8 | preset | 6000 | 3000: 90, 6000: 85 | 90 (30–70) @3000 | 0.20 |",
        "| sort | ghcbc | none | preset | 6000 of 15000 (unfinished) | 3000: 0, 6000: 5 | 5 (30–70) @6000 | 2.00 |",
    ]


def test_frozen_trunk_table_names_each_stage_its_start_and_whether_its_trunk_trains() -> None:
    def entry(curve: list[float], hours: float) -> dict[str, Any]:
        points = [{"step": 1200 * (i + 1), "pc_success": pc} for i, pc in enumerate(curve)]
        points[-1]["train_hours"] = hours
        return {"curve": points, "best": max(curve), "best_step": 1200 * (curve.index(max(curve)) + 1),
                "ci95_best": [20.0, 60.0], "train_steps": 2400}  # fmt: skip

    summaries = {
        "results/frozen_trunk/basketball_none6000_frozen_steps2400/summary.json": {
            "basketball": {"ghcbc": entry([40.0, 35.0], 0.4)}
        },
        "results/frozen_trunk/push_button_a_b_trained_steps2400/summary.json": {
            "push_button": {"ghcbc": entry([5.0, 10.0], 0.9), "row1": entry([15.0, 0.0], 0.5)}
        },
        "results/frozen_trunk/sort_c12000_trained_lr2e-5_steps2400/summary.json": {
            "sort": {"ghcbc": entry([10.0, 20.0], 0.6)}
        },
        "results/augmentation/basketball_none/summary.json": {"basketball": {"ghcbc": entry([0.0], 1.0)}},
    }
    # The first stage's hours up to the checkpoint a stage started from, where its log was there.
    summaries["results/frozen_trunk/basketball_none6000_frozen_steps2400/summary.json"]["basketball"][
        "ghcbc"
    ]["first_stage"] = {
        "checkpoint": "outputs/x/checkpoints/006000/pretrained_model",
        "step": 6000,
        "train_hours": 1.25,
    }
    # Another training seed's record, with its own curve and selected step, gets a row of its own.
    summaries["results/frozen_trunk/basketball_none6000_frozen_steps2400/summary.json"]["basketball"]["ghcbc"][
        "per_seed"
    ] = [
        {"seed": 1000, "selected_step": 1200, "curve": None},
        {"seed": 1001, "selected_step": 2400, "train_hours": 0.3, "first_stage": {"train_hours": 1.5},
         "curve": [{"step": 1200, "pc_success": 5.0, "n_episodes": 20},
                   {"step": 2400, "pc_success": 65.0, "n_episodes": 20}]},
    ]  # fmt: skip
    rows = docs.frozen_trunk_table(summaries).splitlines()[2:]
    assert rows == [
        "| basketball | ghcbc | none6000 | frozen | fresh cosine | 2400 | 1200: 40, 2400: 35 | 40 (20–60) @1200 "
        "| 0.40 + 1.25 |",
        "| basketball | ghcbc (seed 1001) | none6000 | frozen | fresh cosine | 2400 | 1200: 5, 2400: 65 "
        "| 65 (43–82) @2400 | 0.30 + 1.50 |",
        "| push_button | ghcbc | a_b | trained | fresh cosine | 2400 | 1200: 5, 2400: 10 | 10 (20–60) @2400 "
        "| 0.90 + n/a |",
        "| push_button | row1 | a_b | trained | fresh cosine | 2400 | 1200: 15, 2400: 0 | 15 (20–60) @1200 "
        "| 0.50 + n/a |",
        # A constant-rate stage (frozen_trunk.sh's LR) names its rate; its first stage's run is c12000.
        "| sort | ghcbc | c12000 | trained | constant 2e-5 | 2400 | 1200: 10, 2400: 20 | 20 (20–60) @2400 "
        "| 0.60 + n/a |",
    ]


def test_quickstart_table_has_one_row_per_measured_run_oldest_first_and_refuses_reused_phases() -> None:
    def report(date: str, train: int, record: int = 30) -> dict[str, Any]:
        return {"date": date, "cpu_cores": 2, "demos": 50, "preset": "cpu", "steps": 1000, "pc_success": 95.0, "n_episodes": 20,
                "blind_floor_pc_success": 20.0,
                "seconds": {"record": record, "train": train, "evaluate": 60, "total": record + train + 60}}  # fmt: skip

    rows = docs.quickstart_table(
        {
            "results/quickstart/run_2026-12-20.json": report("2026-12-20T16:30", 1000),
            "results/quickstart/run_2026-12-18.json": report("2026-12-18T15:54", 500),
        }
    ).splitlines()[2:]
    assert [r.split(" | ")[7] for r in rows] == ["8.3 min (2.00)", "16.7 min (1.00)"]
    assert [r.split(" | ")[2] for r in rows] == ["all", "all"]  # the whole CPU unless a share is recorded
    emulated = docs.quickstart_table(
        {"results/quickstart/run_x.json": {**report("2026-12-21", 1000), "cpu_share": 0.42}}
    )
    assert emulated.splitlines()[2].split(" | ")[2] == "42 % (emulated slower instance)"
    with pytest.raises(SystemExit, match=re.escape("run_x.json: a quickstart report with reused phases")):
        docs.quickstart_table({"results/quickstart/run_x.json": report("2026-12-20", 1000, record=-1)})
    # The committed reports only: each run's eval file beside it is not a report.
    sources = {str(p.relative_to(docs.REPO)) for p in docs.REPO.glob(docs.TABLES["quickstart"].source)}
    assert sources and all(
        re.fullmatch(r"results/quickstart/run_\d{4}-\d\d-\d\d(_\d+|_share[\d.]+)?\.json", s) for s in sources
    )


def test_seed_curves_put_each_training_seed_on_its_own_row_at_equal_steps() -> None:
    entry = {
        "curve": [{"step": 1500, "pc_success": 0.0}, {"step": 3000, "pc_success": 40.0}],
        "per_seed": [
            {"seed": 1000},
            {"seed": 1001, "curve": [{"step": 3000, "pc_success": 5.0}, {"step": 4500, "pc_success": 10.0}]},
        ],
    }
    rows = docs.seed_curves_table(
        {"sort": {"ghcbc": entry, "act": {"curve": []}, "comparison": None}}
    ).splitlines()
    assert rows[0] == "| task | policy | training seed | 1500 | 3000 | 4500 |"
    assert rows[2:] == ["| sort | ghcbc | 1000 | 0 | 40 | – |", "| sort | ghcbc | 1001 | – | 5 | 10 |"]


def test_seed_tests_table_shows_each_seeds_selected_and_final_test_and_skips_untested_seeds() -> None:
    tested = {
        "seed": 1001,
        "selected_step": 13500,
        "test": {"pc_success": 69.0, "n_episodes": 100},
        "test_zero_z": {"pc_success": 64.0, "n_episodes": 100},
        "history_effect": _effect(69.0, 64.0, 100, [7, 2], 0.1797),
        "final_step": 15000,
        "test_final": {"pc_success": 51.0, "n_episodes": 100},
    }
    untested = {"seed": 1002, "selected_step": None, "test": None}
    baseline = {"seed": 1000, "selected_step": 7500, "test": {"pc_success": 87.0, "n_episodes": 100}}
    summary = {"basketball": {"ghcbc": {"per_seed": [tested, untested]}, "row1": {"per_seed": [baseline]}}}
    assert docs.seed_tests_table(summary).splitlines()[2:] == [
        "| basketball | ghcbc | 1001 | 13500 | 69 (59–77), 100 | 64 | 7 / 2 | 0.180 | 15000: 51 |",
        "| basketball | row1 | 1000 | 7500 | 87 (79–92), 100 | – | – | – | – |",  # older records: no final
    ]


def test_best_recipes_table_has_a_row_per_seed_both_tested_then_the_pooled_row() -> None:
    seed = {"n_episodes": 100, "p_value": 0.5}
    report = {
        "task": "basketball",
        "policies": ["ghcbc", "row1"],
        "summaries": [
            "results/frozen_trunk/two_stage/summary.json",
            "results/basketball_frozen_batch_norm/summary.json",
        ],
        "per_seed": [
            {**seed, "seed": 1000, "steps": [1200, 7500], "pc_success": [63.0, 87.0], "discordant": [2, 26]},
            {**seed, "seed": 1001, "steps": [1200, 13500], "pc_success": [80.0, 71.0], "discordant": [15, 6]},
        ],
        "pooled": {"pc_success": [71.5, 79.0], "n_episodes": 200, "discordant": [17, 32], "p_value": 0.04},
        "per_seed_difference": {
            "per_seed": [-24.0, 9.0],
            "mean": -7.5,
            "ci95": [-217.2, 202.2],
            "n_seeds": 2,
        },
    }
    rows = docs.best_recipes_table(
        {"results/comparison/basketball_two_stage_vs_row1.json": report}
    ).splitlines()
    recipes = "frozen_trunk/two_stage; basketball_frozen_batch_norm"
    assert (
        rows[2]
        == f"| basketball | {recipes} | 1000 | ghcbc @1200 | row1 @7500 | 63 / 87 (100) | 2 / 26 | 0.500 | -24 |"
    )
    assert rows[3].endswith("| 80 / 71 (100) | 15 / 6 | 0.500 | +9 |")
    assert rows[4] == (
        f"| basketball | {recipes} | pooled, 2 seed(s) | ghcbc | row1 | 72 / 79 (200) | 17 / 32 | 0.040 | -8 (95 % CI -217 to +202) |"
    )
    one = {**report, "per_seed": report["per_seed"][:1], "per_seed_difference": {"mean": -24.0, "n_seeds": 1}}
    assert docs.best_recipes_table({"x": one}).splitlines()[-1].endswith("| -24 (one seed: no interval) |")


def test_seeds_headline_names_each_recipe_and_its_seeds_pooled_and_per_seed() -> None:
    pooled = {"pc_success": [56.0, 79.0], "ci95": [[49.1, 62.7], [72.8, 84.1]], "n_episodes": 200}
    report = {
        "task": "basketball",
        "policies": ["ghcbc", "row1"],
        "pooled": pooled,
        "per_seed_difference": {
            "per_seed": [-24.0, -22.0],
            "mean": -23.0,
            "ci95": [-35.7, -10.3],
            "n_seeds": 2,
        },
    }
    files = {
        "results/comparison/basketball_two_stage_vs_row1.json": report,
        "results/comparison/basketball_z_vs_row1.json": {**report, "label": "15000 steps"},
        "results/comparison/sort_none_vs_act.json": {
            "task": "sort",
            "policies": ["ghcbc", "act"],
        },  # nothing paired: no row
    }
    rows = docs.seeds_headline_table(files).splitlines()
    assert len(rows) == 4
    assert rows[2] == (
        "| basketball | two stage | 2 | 56 % (49–63), n = 200 | row1 79 % (73–84) | -24 / -22 | -23 (-36 to -10) |"
    )
    assert rows[3].startswith("| basketball | 15000 steps | 2 |")
    one = {**report, "per_seed_difference": {"per_seed": [-24.0], "mean": -24.0, "n_seeds": 1}}
    assert (
        docs.seeds_headline_table({"results/comparison/basketball_a_vs_row1.json": one})
        .splitlines()[2]
        .endswith("| -24 | -24 (one seed) |")
    )

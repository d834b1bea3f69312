"""The results pipeline of `python -m experiments.reproduce`: validation/test protocol, summary schema, tables,
plots, training hours, and the commands each stage issues (dry runs on fabricated run trees)."""

from __future__ import annotations

import json
import shutil
import sys
import threading
import time
from functools import partial
from pathlib import Path

import pytest
from experiments.reproduce import cli, collect, common, evaluate
from experiments.reproduce.results import (
    EvalPoint,
    is_plateau,
    markdown_table,
    parse_train_log,
    read_eval_info,
    summarise,
    train_hours,
    wilson_interval,
)

FAST = ["--device", "cpu", "--video-backend", "pyav"]  # skip probing torch/torchcodec in most tests


def test_wilson_interval_matches_reference_values() -> None:
    # Reference values from the closed-form Wilson score interval (z = 1.96).
    assert wilson_interval(41, 50) == (69.2, 90.2)
    assert wilson_interval(50, 50) == (92.9, 100.0)
    assert wilson_interval(0, 50) == (0.0, 7.1)
    with pytest.raises(ValueError, match="n=0"):
        wilson_interval(0, 0)


def _pts(tmp_path: Path, rates: dict[int, int], n: int = 50, seed: int = 100_000) -> list[EvalPoint]:
    return [EvalPoint(s, n, k, tmp_path / f"{s}.json", seed) for s, k in rates.items()]


def test_summarise_selects_on_validation_and_reports_test_seeds(tmp_path: Path) -> None:
    val = _pts(tmp_path, {1500: 30, 500: 10, 1000: 30})  # 1000 and 1500 tie: the earlier step wins
    tests = {p.step: p for p in _pts(tmp_path, {1000: 70, 1500: 64}, n=100, seed=200_000)}
    r = summarise(val, {"extra": 1}, tests, prior={}, final_step=1500, hours_at_step={500: 0.25})
    assert (r["best"], r["best_step"], r["final"], r["extra"]) == (60.0, 1000, 60.0, 1)
    assert r["curve"][0] == {
        "step": 500,
        "pc_success": 20.0,
        "n_episodes": 50,
        "seeds": "100000..100049",
        "train_hours": 0.25,
    }
    assert [c["step"] for c in r["curve"]] == [500, 1000, 1500] and "train_hours" not in r["curve"][1]
    assert r["selection"] == {"validation_seeds": "100000..100049", "best_step": 1000}
    best, final = r["test"]["best"], r["test"]["final"]
    assert (best["step"], best["seeds"], best["n_episodes"], best["pc_success"]) == (
        1000,
        "200000..200099",
        100,
        70.0,
    )
    assert best["ci95"] == list(wilson_interval(70, 100)) and final["pc_success"] == 64.0
    assert r["test_latent_prior"] == {"best": None, "final": None}  # asked for, not run yet
    assert "test_latent_prior" not in summarise(val, {})
    assert summarise(val, {})["test"] == {"best": None, "final": None}
    with pytest.raises(ValueError, match="no evaluated checkpoints"):
        summarise([], {})


@pytest.mark.parametrize(
    ("rates", "expected"),
    [
        ({1: 10, 2: 12, 3: 11}, True),  # 20, 24, 22 % of 50: the intervals overlap
        ({1: 5, 2: 25, 3: 45}, False),  # still climbing
        ({1: 10, 2: 11}, False),  # too few checkpoints to tell
        ({1: 0, 2: 48}, True),  # 96 % >= 95 %
        ({1: 0, 2: 0, 3: 10, 4: 11, 5: 10}, True),  # only the last three count
    ],
)
def test_plateau_is_three_overlapping_intervals_or_95_percent(
    tmp_path: Path, rates: dict[int, int], expected: bool
) -> None:
    assert is_plateau(_pts(tmp_path, rates)) is expected


LOG = (
    "INFO 2026-12-14 10:00:00 ot_train.py:272 {'batch_size': 8,\n 'steps': 300}\n"
    "Training:   0%|  | 0/300 [00:00<?, ?step/s]INFO 2026-12-14 10:00:01 ot_train.py:597 Start offline training\n"
    "Training:  16%|  | 50/300 [00:18<05:45]\rINFO 2026-12-14 10:06:00 ot_train.py:641 step:50 smpl:400 loss:9\n"
    "INFO 2026-12-14 10:12:00 ot_train.py:641 step:100 smpl:800 loss:5\n"
    "INFO 2026-12-14 10:12:01 ot_train.py:687 Checkpoint policy after step 100\n"
    "INFO 2026-12-14 10:18:00 ot_train.py:641 step:150 smpl:1K loss:4\n"
    # interrupted here; resumed from step 100 the next day, appending to the same log
    "INFO 2026-12-15 09:00:00 ot_train.py:597 Start offline training on a fixed dataset\n"
    "INFO 2026-12-15 09:30:00 ot_train.py:641 step:150 smpl:1K loss:4\n"
    "INFO 2026-12-15 10:00:00 ot_train.py:641 step:200 smpl:2K loss:3\n"
    "INFO 2026-12-15 10:00:02 ot_train.py:687 Checkpoint policy after step 200\n"
)


def test_train_hours_sums_sessions_between_their_first_and_last_step_lines(tmp_path: Path) -> None:
    sessions = parse_train_log(LOG)
    assert [s.hours for s in sessions] == [0.2, 0.5]  # 10:06-10:18 and 09:30-10:00
    (tmp_path / "ghcbc.train.log").write_text(LOG)
    total, at_step = train_hours([tmp_path / "ghcbc.train.log", tmp_path / "absent.log"])
    assert total == pytest.approx(0.7)
    # Step 100 at 10:12 (0.1 h in); step 200 at the end of session 2, clipped to its last step line.
    assert at_step == {100: pytest.approx(0.1, abs=1e-3), 200: pytest.approx(0.7)}
    assert train_hours([tmp_path / "absent.log"]) == (None, {})


def test_a_second_stage_knows_its_first_stage_and_what_it_cost(tmp_path: Path) -> None:
    from experiments.reproduce.seeds import first_stage, keep_known_cost

    stage1 = tmp_path / "stage1" / "basketball" / "ghcbc"
    ckpt = stage1 / "checkpoints" / "000100" / "pretrained_model"
    ckpt.mkdir(parents=True)
    (stage1.parent / "ghcbc.train.log").write_text(LOG)
    stage2 = tmp_path / "stage2" / "basketball" / "ghcbc"
    stage2.mkdir(parents=True)
    launch = stage2.parent / "ghcbc.train.json"
    launch.write_text(json.dumps({"command": f"lerobot-train --policy.path={ckpt} --steps=1200"}))
    start = first_stage(stage2)
    assert start == {"checkpoint": common.rel(ckpt), "step": 100, "train_hours": pytest.approx(0.1, abs=1e-3)}
    (stage1.parent / "ghcbc.train.log").unlink()  # the first stage's run is gone: its cost is unknown
    gone = first_stage(stage2)
    assert gone["train_hours"] is None
    keep_known_cost(gone, {**start, "checkpoint": "elsewhere"})  # another first stage's cost is not its
    assert gone["train_hours"] is None
    keep_known_cost(gone, start)  # an earlier collect read it while the run was there: kept
    assert gone == start
    launch.write_text(json.dumps({"command": "lerobot-train --policy.type=ghcbc --steps=1200"}))
    assert first_stage(stage2) is None  # trained from scratch


def _eval(
    path: Path, n: int, k: int, failures: dict[str, int] | None = None, over_goal: int | None = None
) -> None:
    path.mkdir(parents=True)
    info: dict = {
        "overall": {"pc_success": 100 * k / n, "n_episodes": n},
        "per_task": [{"metrics": {"successes": [True] * k + [False] * (n - k)}}],
    }
    if failures is not None:
        info["ghcbc_outcomes"] = {"failures": failures, "episodes": [], "timeout_over_goal": over_goal}
    (path / "eval_info.json").write_text(json.dumps(info))


def test_read_eval_info_counts_successes_and_failure_categories(tmp_path: Path) -> None:
    _eval(tmp_path / "a", 20, 7, {"wrong_box": 9, "timeout": 4})
    p = read_eval_info(tmp_path / "a" / "eval_info.json", 1000, seed=100_000)
    assert (p.n_success, p.seeds, p.failures) == (7, "100000..100019", {"wrong_box": 9, "timeout": 4})
    assert p.timeout_over_goal is None  # evaluated before held_over_goal was recorded
    _eval(tmp_path / "b", 20, 7)  # evaluated before failure categories existed
    assert read_eval_info(tmp_path / "b" / "eval_info.json", 1000).failures == {}


def test_timeouts_over_the_goal_reach_the_test_record_and_the_failure_table(tmp_path: Path) -> None:
    _eval(tmp_path / "t", 100, 15, {"no_grasp": 45, "timeout": 33, "dropped": 7}, over_goal=21)
    test = read_eval_info(tmp_path / "t" / "eval_info.json", 12000, seed=200_000)
    val = _pts(tmp_path / "v", {12000: 4})
    entry = summarise(val, {}, tests={12000: test})
    assert entry["test"]["best"]["timeout_over_goal"] == 21 and entry["failures_timeout_over_goal"] == 21
    meta = {"train_steps": 12000, "batch_size": 8, "n_demos": 50}
    table = markdown_table({"sort": {"ghcbc": {**entry, **meta}}})
    assert "no_grasp 45 (45 %), timeout 33 (33 %, 21 over the goal), dropped 7 (7 %)" in table


def _fake_run(
    runs: Path,
    task: str,
    pol: str,
    val: dict[int, int],
    steps: int,
    tests: dict[int, int] | None = None,
    prior: dict[int, int] | None = None,
    n_val: int = 20,
    backbone: str = "small_cnn",
) -> Path:
    """A run tree as reproduce.py and lerobot-train/-eval leave it (no weights, fabricated evals)."""
    run = runs / task / pol
    config = {
        "type": "act" if pol == "act" else "ghcbc",
        "vision_backbone": backbone,
        "pretrained_backbone_weights": None,
        "input_features": {
            "observation.state": {"type": "STATE", "shape": [8]},
            "observation.images.wrist": {"type": "VISUAL", "shape": [3, 120, 160]},
        },
    }
    for step in val:
        model = run / "checkpoints" / f"{step:06d}" / "pretrained_model"
        model.mkdir(parents=True)
        (model / "model.safetensors").write_bytes(b"")
        (model / "config.json").write_text(json.dumps(config))
    for step, k in val.items():
        _eval(run / "eval" / f"{step:06d}", n_val, k, {"timeout": n_val - k})
    for sub, evals in (("test", tests), ("test_prior", prior)):
        for step, k in (evals or {}).items():
            _eval(run / sub / f"{step:06d}", 100, k, {"wrong_box": 100 - k} if sub == "test" else None)
    last = run / "checkpoints" / "last"
    (last / "training_state").mkdir(parents=True)
    (last / "training_state" / "training_step.json").write_text(json.dumps({"step": steps}))
    (last / "pretrained_model").mkdir()
    cfg = {"steps": steps, "batch_size": 8, "save_freq": 500, "num_workers": 1}
    (last / "pretrained_model" / "train_config.json").write_text(json.dumps(cfg))
    return run


def _dirs(tmp_path: Path) -> tuple[Path, Path, Path, list[str]]:
    runs, data, results = tmp_path / "runs", tmp_path / "data", tmp_path / "results"
    for space in ("ee_pose", "joint"):
        (data / f"sort_{space}" / "meta").mkdir(parents=True)
        (data / f"sort_{space}" / "meta" / "info.json").write_text(json.dumps({"total_episodes": 50}))
    return (
        runs,
        data,
        results,
        ["--runs-dir", str(runs), "--data-dir", str(data), "--results-dir", str(results)],
    )


@pytest.mark.slow
def test_collect_writes_the_issue_12_schema_table_and_plot(tmp_path: Path) -> None:
    runs, _, results, paths = _dirs(tmp_path)
    g_run = _fake_run(
        runs, "sort", "ghcbc", {500: 12, 1000: 15, 1500: 15}, 1500, {1000: 90, 1500: 86}, {1000: 40}
    )
    (runs / "sort" / "ghcbc.train.log").write_text(
        LOG.replace("step 100", "step 500").replace("step 200", "step 1500")
    )
    _fake_run(runs, "sort", "act", {500: 2, 1000: 12, 1500: 8}, 1500, {1000: 55, 1500: 40})
    _fake_run(runs, "sort", "row1", {500: 6, 1000: 13, 1500: 14}, 1500, {1500: 70})
    _fake_run(runs, "sort", "row2", {1000: 3}, 1000)
    (results).mkdir()
    (results / "blind_floor.json").write_text(
        json.dumps({"sort": {"pc_success": 4.0, "n_episodes": 100, "seed": 200000, "successes": [True] * 4 + [False] * 96,
                             "failures": {"wrong_box": 50}, "dataset": "data/sort_ee_pose"}})
    )  # fmt: skip
    video = g_run / "test" / "001000" / "videos" / "ghcbc_sawyer_0" / "eval_episode_0.mp4"
    video.parent.mkdir(parents=True)
    video.write_bytes(b"not really an mp4")
    stale = results / "eval" / "basketball" / "act" / "003000.json"  # from a run no longer on disk
    stale.parent.mkdir(parents=True)
    stale.write_text("{}")
    cli.main(["collect", "--tasks", "sort", *FAST, *paths])

    summary = json.loads((results / "summary.json").read_text())
    g, a, r1 = summary["sort"]["ghcbc"], summary["sort"]["act"], summary["sort"]["row1"]
    assert {
        "best",
        "final",
        "ci95_best",
        "n_episodes",
        "train_steps",
        "batch_size",
        "n_demos",
        "command",
    } <= g.keys()
    assert g["curve"][1] == {"step": 1000, "pc_success": 75.0, "n_episodes": 20, "seeds": "100000..100019"}
    assert g["selection"] == {"validation_seeds": "100000..100019", "best_step": 1000}  # tie -> earlier
    assert g["test"]["best"]["pc_success"] == 90.0 and g["test"]["final"]["step"] == 1500
    assert g["test"]["best"]["eval_info"].endswith("results/test/sort/ghcbc/001000.json")
    assert g["test_latent_prior"]["best"]["pc_success"] == 40.0 and g["test_latent_prior"]["final"] is None
    assert "test_latent_prior" not in a
    assert g["plateau"] is True and a["plateau"] is False  # act: 10 % then 60 %: the intervals do not meet
    assert g["train_hours"] == pytest.approx(0.7) and g["curve"][0]["train_hours"] == pytest.approx(
        0.1, abs=1e-3
    )
    assert (g["image_shape"], g["backbone"]) == ([3, 120, 160], "small_cnn")
    assert g["failures"] == {"wrong_box": 10} and g["failures_from"] == "test, step 1000"
    assert (
        r1["test"]["best"] == r1["test"]["final"] and r1["test"]["final"]["pc_success"] == 70.0
    )  # best == final
    assert g["blind_floor"]["pc_success"] == 4.0 and g["blind_floor"]["ci95"] == list(wilson_interval(4, 100))
    assert "--policy.pose_input=joint" in r1["command"] and "sort_joint" in r1["command"]
    assert "--policy.type=act" in a["command"] and "--steps=1500" in a["command"]

    table = (results / "table.md").read_text()
    # Headline from the test fields: GHCBC 90 vs ACT 55 and row 1 70; the gap is to the stronger (row 1).
    assert (
        "| sort | 90 (83–94) | 55 (45–64) | 70 (60–78) | +20 (vs row 1) | 86 | 40 | 70 | 40 | 4 | 1500 / 1500 / 1500 |"
        in table
    )
    assert "paper protocol" in table and "| 75 / 60 / 70 | 96 / 70 |" in table
    assert (
        "Mean GHCBC − stronger baseline over 1 task(s), final checkpoint, test seeds: +16.0 points." in table
    )
    assert "| 2 (row2) | joint | EE | CVAE | n/a | n/a |" in table
    assert "| sort | ghcbc | test, step 1000 | wrong_box 10 (10 %) |" in table
    assert "| sort | blind floor | 100 ep. from seed 200000 | wrong_box 50 (50 %) |" in table
    assert (results / "sort_success_vs_step.png").stat().st_size > 1000
    # Every number is backed by a copy of its eval_info.json inside results/.
    assert (
        json.loads((results / "eval" / "sort" / "act" / "001000.json").read_text())["overall"]["pc_success"]
        == 60.0
    )
    assert (results / "test_prior" / "sort" / "ghcbc" / "001000.json").exists()
    assert (results / "videos" / "sort_ghcbc_test_step1000.mp4").read_bytes() == b"not really an mp4"
    assert not stale.exists() and (results / "blind_floor.json").exists()
    # Collecting with a narrower --tasks/--policies must not drop results already on disk.
    cli.main(["collect", "--tasks", "push_button", "--policies", "act", *FAST, *paths])
    again = json.loads((results / "summary.json").read_text())
    assert set(again["sort"]) == {"ghcbc", "act", "row1", "row2"}
    # A run gone from disk (another machine, outputs/ lost) keeps its entry and its eval copies.
    shutil.rmtree(runs / "sort" / "act")
    cli.main(["collect", *FAST, *paths])
    kept_summary = json.loads((results / "summary.json").read_text())["sort"]
    kept = kept_summary["act"]
    assert kept == {**again["sort"]["act"], "carried_over": True}
    assert list(kept_summary) == ["ghcbc", "act", "row1", "row2"]  # the table's order, kept or not
    files = collect.files_of(kept)
    assert len(files) >= 5 and all((common.REPO / f).exists() for f in files)
    # ... until it is forgotten on purpose.
    cli.main(["collect", "--forget", "sort/act", *FAST, *paths])
    assert "act" not in json.loads((results / "summary.json").read_text())["sort"]
    assert not any((common.REPO / f).exists() for f in files)


def test_tables_read_old_summary_entries_as_not_available() -> None:
    old = {"best": 82.0, "best_step": 2500, "final": 82.0, "final_step": 2500, "ci95_best": [69.2, 90.2],
           "ci95_final": [69.2, 90.2], "n_episodes": 50, "curve": [[500, 10.0], [2500, 82.0]],
           "train_steps": 2500, "batch_size": 8, "n_demos": 50}  # fmt: skip
    table = markdown_table({"push_button": {"ghcbc": old, "act": {**old, "best": 100.0}}})
    assert "| push_button | n/a | n/a | n/a | n/a | n/a |" in table
    assert "Mean GHCBC − stronger baseline, best-by-validation checkpoint: n/a" in table
    assert "| 82 / 100 / – |" in table  # the paper protocol's numbers stay readable beside
    assert "| push_button | ghcbc | n/a | n/a | 82 (69–90) | 2500 |" in table


def _commands(capsys: pytest.CaptureFixture) -> list[str]:
    return [line[2:] for line in capsys.readouterr().out.splitlines() if line.startswith("+ ")]


def test_train_dry_run_uses_equal_budgets_devices_and_the_matching_datasets(
    tmp_path: Path, capsys: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(common, "GHCBC_PRESET", "tiny")  # the lead switches presets here
    argv = ["train", "--tasks", "basketball", "--steps", "700", "--batch-size", "4", "--dry-run"]
    cli.main([*argv, "--device", "cuda", "--video-backend", "torchcodec", "--runs-dir", str(tmp_path)])
    cmds = _commands(capsys)
    assert len(cmds) == 3  # ghcbc, act, row1 on every task; ablation rows are sorting-only
    ghcbc, act, row1 = cmds
    for c in cmds:
        assert "--steps=700" in c and "--batch_size=4" in c and "--save_freq=70" in c  # 10 % of the run
        assert "--policy.device=cuda" in c and "--dataset.video_backend=torchcodec" in c
    assert (
        "--policy.type=ghcbc" in ghcbc and "basketball_ee_pose" in ghcbc and "--policy.dim_model=32" in ghcbc
    )
    assert "--policy.type=act" in act and "basketball_joint" in act and "--policy.dim_model=256" in act
    assert "--policy.type=ghcbc" in row1 and "basketball_joint" in row1 and "--policy.dim_model=32" in row1
    assert "--policy.pose_input=joint --policy.latent=cvae --policy.ee_pose_key=null" in row1


def test_paper_preset_keeps_imagenet_weights_unless_told_none(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    base = ["train", "--tasks", "sort", "--policies", "ghcbc", "act", "--preset", "paper", "--dry-run", *FAST]
    cli.main([*base, "--runs-dir", str(tmp_path)])
    ghcbc, _act = _commands(capsys)
    assert "pretrained_backbone_weights" not in ghcbc  # GHCBCConfig's paper default: "DEFAULT"
    cli.main([*base, "--pretrained-weights", "none", "--runs-dir", str(tmp_path)])
    for c in _commands(capsys):
        assert c.count("--policy.pretrained_backbone_weights=") == 1 and "weights=null" in c


def test_policy_flags_override_the_preset_in_their_own_directories(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    dirs = ["--runs-dir", str(tmp_path / "runs"), "--results-dir", str(tmp_path / "results")]
    base = ["train", "--tasks", "basketball", "--policies", "row1", "--dry-run", *FAST]
    cli.main([*base, *dirs, "--policy-flag", "backbone_norm=frozen_batch_norm"])
    (cmd,) = _commands(capsys)
    assert cmd.index("--policy.backbone_norm=frozen_batch_norm") > cmd.index("--policy.latent=cvae")
    assert f"--output_dir={tmp_path / 'runs'}/basketball/row1" in cmd
    for argv, message in (
        ([*base, "--policy-flag", "backbone_norm=frozen_batch_norm"], "needs its own --runs-dir"),
        ([*base, *dirs, "--policy-flag", "backbone_norm"], "'backbone_norm': expected KEY=VALUE"),
    ):
        with pytest.raises(SystemExit):
            cli.parse_args(argv)
        assert message in capsys.readouterr().err


def test_train_flags_end_the_command_in_their_own_directories(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    dirs = ["--runs-dir", str(tmp_path / "runs"), "--results-dir", str(tmp_path / "results")]
    base = ["train", "--tasks", "basketball", "--policies", "ghcbc", "act", "--dry-run", *FAST]
    cli.main([*base, *dirs, "--train-flag", "dataset.image_transforms.enable=true"])
    for cmd in _commands(capsys):  # every policy gets it, after LeRobot's own flags (last one wins)
        assert cmd.endswith("--dataset.image_transforms.enable=true")
    for argv, message in (
        ([*base, "--train-flag", "seed=7"], "--train-flag 'seed=7' needs its own --runs-dir"),
        ([*base, *dirs, "--train-flag", "seed"], "'seed': expected KEY=VALUE"),
    ):
        with pytest.raises(SystemExit):
            cli.parse_args(argv)
        assert message in capsys.readouterr().err


def test_init_from_starts_from_a_checkpoint_through_lerobots_fine_tuning_path(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    ckpt = tmp_path / "stage1" / "pretrained_model"
    ckpt.mkdir(parents=True)
    dirs = ["--runs-dir", str(tmp_path / "runs"), "--results-dir", str(tmp_path / "results")]
    base = ["train", "--tasks", "basketball", "--policies", "ghcbc", "--dry-run", *FAST]
    stage2 = [*base, "--init-from", str(ckpt), "--policy-flag", "freeze_backbone=true"]
    with pytest.raises(SystemExit):
        cli.parse_args([*stage2, *dirs])
    assert f"--init-from {ckpt}: not a checkpoint" in capsys.readouterr().err
    (ckpt / "config.json").write_text("{}")
    (ckpt / "model.safetensors").write_bytes(b"")
    old = tmp_path / "old" / "pretrained_model"
    shutil.copytree(ckpt, old)
    (old / "policy_preprocessor.json").write_text('{"steps": [{"registry_name": "normalizer_processor"}]}')
    for argv, message in (
        ([*stage2, *dirs, "--policies", "ghcbc", "row1"], "from one checkpoint"),
        ([*base, *dirs, "--init-from", str(old)], "upgrade_checkpoint"),  # fine-tuned it would train wrong
        (stage2, f"--init-from {ckpt} needs its own --runs-dir"),  # never the headline runs
    ):
        with pytest.raises(SystemExit):
            cli.parse_args(argv)
        assert message in capsys.readouterr().err
    cli.main([*stage2, *dirs])
    (cmd,) = _commands(capsys)
    # LeRobot refuses --policy.type beside --policy.path: the checkpoint's config names the policy
    # and its preset; the experiment's flags override it.
    assert "--policy.type" not in cmd and "--policy.dim_model" not in cmd
    assert f"--policy.path={ckpt} --policy.freeze_backbone=true" in cmd
    assert f"--output_dir={tmp_path / 'runs'}/basketball/ghcbc" in cmd


def test_train_resumes_on_this_machines_device(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    _fake_run(tmp_path, "sort", "ghcbc", {500: 1}, 500)
    argv = ["train", "--tasks", "sort", "--policies", "ghcbc", "--steps", "5000", "--dry-run"]
    cli.main([*argv, "--device", "mps", "--video-backend", "pyav", "--runs-dir", str(tmp_path)])
    (cmd,) = _commands(capsys)
    assert "--resume=true" in cmd and "checkpoints/last/pretrained_model/train_config.json" in cmd
    assert "--steps=5000 --save_freq=500 --policy.device=mps --dataset.video_backend=pyav" in cmd


def test_defaults_pick_the_best_device_and_decoder(monkeypatch: pytest.MonkeyPatch) -> None:
    import lerobot_ghcbc.datasets.video as video
    import lerobot_ghcbc.device as device

    monkeypatch.setattr(device, "best_device", lambda: "cuda")
    monkeypatch.setattr(video, "best_video_backend", lambda: "torchcodec")
    a = cli.parse_args(["train", "--steps", "95"])
    assert (a.device, a.video_backend, a.save_freq, a.val_episodes, a.test_episodes) == (
        "cuda",
        "torchcodec",
        9,
        20,
        100,
    )


@pytest.mark.parametrize(
    "flag", ["--steps", "--val-episodes", "--test-episodes", "--batch-size", "--save-freq"]
)
def test_bad_budgets_are_refused_by_name(flag: str, capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit):
        cli.parse_args(["train", flag, "0", *FAST])
    assert f"{flag} must be > 0, got 0" in capsys.readouterr().err


def test_evaluate_validates_every_checkpoint_and_skips_finished_ones(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    run = _fake_run(tmp_path, "sort", "act", {500: 1, 1000: 2, 1500: 3}, 1500)
    for step in (500, 1000):
        shutil.rmtree(run / "eval" / f"{step:06d}")
    (run / "eval" / "000500.partial").mkdir()  # an interrupted evaluation is redone, not counted
    base = [
        "evaluate",
        "--tasks",
        "sort",
        "--policies",
        "act",
        "--runs-dir",
        str(tmp_path),
        "--dry-run",
        "--confirm-episodes",
        "0",
        *FAST,
    ]

    cli.main(base)
    cmds = _commands(capsys)
    assert [("000500" in c, "001000" in c) for c in cmds] == [(True, False), (False, True)]  # 1500 is done
    assert all(
        "--env.action_space=joint" in c and "--seed=100000" in c and "--eval.n_episodes=20" in c for c in cmds
    )

    cli.main([*base, "--eval-steps", "1000", "--val-episodes", "30"])
    (cmd,) = _commands(capsys)
    assert "checkpoints/001000/pretrained_model" in cmd and "--eval.n_episodes=30" in cmd


def test_test_stage_scores_best_by_validation_and_final_on_test_seeds(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    _fake_run(tmp_path, "sort", "ghcbc", {500: 4, 1000: 15, 1500: 15, 2000: 9}, 2000, tests={1000: 80})
    _fake_run(tmp_path, "sort", "row1", {500: 4, 1000: 20}, 1000)
    _fake_run(tmp_path, "sort", "act", {500: 4}, 500)
    (
        tmp_path / "sort" / "act" / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
    ).write_text(json.dumps({"steps": 3000}))  # act is still training
    base = [
        "test",
        "--tasks",
        "sort",
        "--runs-dir",
        str(tmp_path),
        "--dry-run",
        "--confirm-episodes",
        "0",
        *FAST,
    ]
    cli.main(base)
    out = capsys.readouterr().out
    cmds = [c[2:] for c in out.splitlines() if c.startswith("+ ")]
    # ghcbc: best 1000 (tie with 1500 -> earlier) is tested already; every run's headline tests
    # (ghcbc's final 2000; row1: best == final == 1000, once) come before the z=0 runs. act:
    # unfinished, skipped.
    where = [
        (c.split("--output_dir=")[1].split()[0].split(str(tmp_path))[1], "latent_prior" in c) for c in cmds
    ]
    assert where == [
        ("/sort/ghcbc/test/002000.partial", False),
        ("/sort/row1/test/001000.partial", False),
        ("/sort/ghcbc/test_prior/001000.partial", True),
        ("/sort/ghcbc/test_prior/002000.partial", True),
    ]
    assert all("--seed=200000" in c and "--eval.n_episodes=100" in c for c in cmds)
    assert "--env.action_space=joint" in cmds[1] and "sort/act: training not finished" in out.replace(
        str(tmp_path), ""
    )
    cli.main([*base, "--policies", "act", "--test-unfinished"])
    (cmd,) = _commands(capsys)
    assert "/sort/act/test/000500.partial" in cmd
    cli.main([*base, "--policies", "ghcbc", "--no-prior-test"])  # a comparison without the z = 0 runs
    (cmd,) = _commands(capsys)
    assert "/sort/ghcbc/test/002000.partial" in cmd and "latent_prior" not in cmd


def test_eval_jobs_run_side_by_side_in_order_on_their_share_of_the_cores(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    a = cli.parse_args(["test", "--eval-jobs", "2", *FAST])
    together = threading.Barrier(2, timeout=10)  # breaks unless two jobs run at the same time
    started: list[int] = []

    def job(i: int) -> None:
        started.append(i)
        together.wait()

    evaluate.run_jobs(a, [partial(job, i) for i in range(4)])
    assert started[:2] in ([0, 1], [1, 0]) and sorted(started) == [0, 1, 2, 3]

    def fails() -> None:
        raise RuntimeError("eval 1 failed")

    finished: list[str] = []
    with pytest.raises(RuntimeError, match="eval 1 failed"):
        evaluate.run_jobs(a, [fails, lambda: (time.sleep(0.2), finished.append("other"))])
    assert finished == ["other"]  # the other evaluation is not abandoned

    log = tmp_path / "env.log"
    cmd = [
        sys.executable,
        "-c",
        "import os; print(os.environ['OMP_NUM_THREADS'], os.environ['MKL_NUM_THREADS'])",
    ]
    common.run(cmd, dry_run=False, log=log, threads=3)
    assert log.read_text().split("\n")[-2] == "3 3"
    monkeypatch.setattr(evaluate.os, "cpu_count", lambda: 2)
    seen: list[int | None] = []

    def fake_eval(cmd: list[str], dry_run: bool, log: Path, threads: int | None = None) -> None:
        seen.append(threads)
        Path(next(c for c in cmd if c.startswith("--output_dir=")).split("=", 1)[1]).mkdir()

    monkeypatch.setattr(evaluate, "run", fake_eval)
    model = tmp_path / "model"
    evaluate.evaluate_into(a, "sort", "ghcbc", model, tmp_path / "out2", 200_000, 2)
    one_job = cli.parse_args(["test", *FAST])
    evaluate.evaluate_into(one_job, "sort", "ghcbc", model, tmp_path / "out1", 200_000, 2)
    assert seen == [1, None]  # 2 jobs on 2 cores: one thread each; one job: torch's default
    with pytest.raises(SystemExit):
        cli.parse_args(["test", "--eval-jobs", "0", *FAST])


def test_selection_waits_for_its_confirmations_and_follows_them(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    run = _fake_run(tmp_path, "basketball", "ghcbc", {500: 4, 1000: 15, 1500: 14, 2000: 12}, 2000)
    base = ["--tasks", "basketball", "--policies", "ghcbc", "--runs-dir", str(tmp_path), "--dry-run", *FAST]
    cli.main(["evaluate", *base])  # every checkpoint validated: the top 3 (1000, 1500, 2000) again, on 50
    cmds = _commands(capsys)
    assert [c.split("eval_confirm/")[1][:6] for c in cmds] == ["001000", "001500", "002000"]
    assert all("--eval.n_episodes=50" in c and "--seed=100000" in c for c in cmds)
    cli.main(["test", *base])  # unconfirmed: nothing is tested
    assert not _commands(capsys)
    for step, k in ((1000, 30), (1500, 41), (2000, 33)):
        _eval(run / "eval_confirm" / f"{step:06d}", 50, k, None)
    cli.main(["test", *base])  # 1500 wins on 50 episodes though 1000 led on 20
    chosen = [c for c in _commands(capsys) if "latent_prior" not in c]
    assert ["/test/001500." in chosen[0], "/test/002000." in chosen[1]] == [True, True]


def test_training_seeds_get_their_own_runs(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    argv = ["train", "--tasks", "sort", "--policies", "ghcbc", "--train-seeds", "1000", "1001", "--dry-run"]
    cli.main([*argv, *FAST, "--runs-dir", str(tmp_path)])
    first, second = _commands(capsys)
    assert "--seed=1000" in first and f"--output_dir={tmp_path}/sort/ghcbc " in first
    assert "--seed=1001" in second and f"--output_dir={tmp_path}/sort/ghcbc_seed1001 " in second
    with pytest.raises(SystemExit):
        cli.parse_args([*argv[:-1], "1000", *FAST])
    assert "expected distinct seeds" in capsys.readouterr().err


def test_blind_floor_stage_runs_the_packaged_command_once_per_task(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    if not evaluate.blind_floor_available():
        pytest.skip("lerobot_ghcbc.evaluation.blind_floor is not in this checkout")
    results = tmp_path / "results"
    results.mkdir()
    (results / "blind_floor.json").write_text(json.dumps({"sort": {"seed": 200000, "n_episodes": 100}}))
    cli.main(["blind-floor", "--results-dir", str(results), "--data-dir", str(tmp_path), "--dry-run", *FAST])
    cmds = _commands(capsys)
    assert (
        len(cmds) == 2 and "--task=push_button" in cmds[0] and "--task=basketball" in cmds[1]
    )  # sort is done
    assert "push_button_ee_pose" in cmds[0] and "--seed=200000" in cmds[0] and "--n-episodes=100" in cmds[0]


def test_collect_with_nothing_evaluated_writes_nothing(tmp_path: Path) -> None:
    cli.main(["collect", *FAST, "--runs-dir", str(tmp_path / "runs"), "--results-dir", str(tmp_path / "res")])
    assert not (tmp_path / "res").exists()


def _recording(root: Path, **info: object) -> None:
    (root / "meta").mkdir(parents=True)
    (root / "meta" / "info.json").write_text("{}")
    (root / "meta" / "ghcbc_recording.json").write_text(json.dumps(info))


def test_evaluations_run_the_episode_length_the_demos_were_recorded_with(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    data = tmp_path / "data"
    for space in ("ee_pose", "joint"):
        _recording(data / f"sort_{space}", episode_length=240, expert_options={"carry_height": 0.4})
    for stage in ("evaluate", "test"):
        runs = tmp_path / stage
        for task in ("sort", "push_button"):
            run = _fake_run(runs, task, "act", {500: 1}, 500)
            if stage == "evaluate":
                shutil.rmtree(run / "eval" / "000500")
        argv = [stage, "--tasks", "sort", "push_button", "--policies", "act", "--runs-dir", str(runs)]
        cli.main([*argv, "--data-dir", str(data), "--dry-run", "--confirm-episodes", "0", *FAST])
        sort, push = _commands(capsys)
        assert "--env.task=sort" in sort and "--env.episode_length=240" in sort
        assert "--env.task=push_button" in push and "episode_length" not in push  # the task's default
    argv = ["blind-floor", "--tasks", "sort", "--data-dir", str(data), "--results-dir", str(tmp_path)]
    cli.main([*argv, "--dry-run", *FAST])
    (floor,) = _commands(capsys)
    assert "--episode-length=240" in floor


def test_record_passes_the_world_options_and_refuses_demos_of_another_world(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    base = ["record", "--data-dir", str(tmp_path), "--dry-run", *FAST]
    cli.main([*base, "--tasks", "sort", "push_button", "--carry-height", "0.4", "--episode-length", "240"])
    cmds = _commands(capsys)
    assert len(cmds) == 4  # two tasks, EE and joint demos
    for c in cmds:
        assert "--episode-length 240" in c
        assert ("--carry-height 0.4" in c) == ("--task sort" in c)  # the sort expert's option only
    _recording(tmp_path / "sort_ee_pose", episode_length=None, expert_options={"carry_height": 0.2})
    with pytest.raises(
        SystemExit, match=r"--carry-height 0.4: .*sort_ee_pose was recorded with 0.2; pass another --data-dir"
    ):
        cli.main([*base, "--tasks", "sort", "--carry-height", "0.4"])
    cli.main([*base, "--tasks", "sort"])  # no option asked: the recorded world is reused
    assert "sort_ee_pose exists, skipping" in capsys.readouterr().out


def test_collect_counts_training_seeds_the_history_and_the_stronger_baseline(tmp_path: Path) -> None:
    runs, _, results, paths = _dirs(tmp_path)
    _fake_run(runs, "sort", "ghcbc", {500: 12, 1000: 15}, 1000, {1000: 90}, {1000: 40})
    _fake_run(runs, "sort", "ghcbc_seed1001", {500: 16, 1000: 10}, 1000, {500: 80, 1000: 30}, {500: 80})
    _fake_run(runs, "sort", "act", {500: 2, 1000: 12}, 1000, {1000: 55})
    _fake_run(runs, "sort", "act_seed1001", {500: 9, 1000: 3}, 1000, {500: 70})
    _fake_run(runs, "sort", "row1", {500: 6, 1000: 13}, 1000, {1000: 50})
    cli.main(["collect", "--tasks", "sort", "--confirm-episodes", "0", *FAST, *paths])
    summary = json.loads((results / "summary.json").read_text())
    g, act = summary["sort"]["ghcbc"], summary["sort"]["act"]
    assert [(r["seed"], r["selected_step"], r["test"]["pc_success"]) for r in g["per_seed"]] == [
        (1000, 1000, 90.0),
        (1001, 500, 80.0),  # its own selection, on its own validation curve
    ]
    assert g["pooled_test"] == {"pc_success": 85.0, "ci95": [79.4, 89.3], "n_episodes": 200, "n_seeds": 2}
    # z = 0 loses 50 episodes the encoder's z wins on seed 1000 and none on seed 1001
    assert g["history_effect"]["discordant"] == [50, 0] and g["history_effect"]["p_value"] < 1e-6
    # and each seed its own paired test, beside the validation curve its step was chosen on
    assert [r["history_effect"]["discordant"] for r in g["per_seed"]] == [[50, 0], [0, 0]]
    assert [(c["step"], c["pc_success"]) for c in g["per_seed"][1]["curve"]] == [(500, 80.0), (1000, 50.0)]
    # the final checkpoint's test is kept beside the selected one's, with its file committed
    other = g["per_seed"][1]
    assert (other["final_step"], other["test_final"]["pc_success"]) == (1000, 30.0)
    assert (common.REPO / other["test_final"]["eval_info"]).is_file()
    assert act["pooled_test"]["pc_success"] == 62.5  # (55 + 70) / 2: stronger than row 1's 50
    comparison = g["comparison"]
    assert comparison["stronger_baseline"] == "act" and comparison["pooled_difference"] == 22.5
    assert comparison["per_seed_difference"]["per_seed"] == [35.0, 10.0]
    assert comparison["per_seed_difference"]["same_sign"]
    # the other seed's eval files are committed beside the default seed's
    for sub in ("eval", "test", "test_prior"):
        assert (results / sub / "sort" / "ghcbc_seed1001").is_dir(), sub
    # a seed's run gone (outputs/ lost with the machine): its record and its committed files stay
    shutil.rmtree(runs / "sort" / "ghcbc_seed1001")
    cli.main(["collect", "--tasks", "sort", "--confirm-episodes", "0", *FAST, *paths])
    again = json.loads((results / "summary.json").read_text())["sort"]["ghcbc"]
    assert [r["seed"] for r in again["per_seed"]] == [1000, 1001] and again["per_seed"][1]["carried_over"]
    assert again["pooled_test"] == g["pooled_test"] and again["history_effect"] == g["history_effect"]
    for sub in ("eval", "test", "test_prior"):
        assert any((results / sub / "sort" / "ghcbc_seed1001").glob("*.json")), sub


@pytest.mark.slow
def test_collect_drops_a_gone_seed_only_when_forgotten_or_pooled_with_another_training(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    runs, _, results, paths = _dirs(tmp_path)
    collect = ["collect", "--tasks", "sort", "--confirm-episodes", "0", *FAST, *paths]
    _fake_run(runs, "sort", "ghcbc", {500: 12, 1000: 15}, 1000, {1000: 90}, {1000: 40})
    _fake_run(runs, "sort", "ghcbc_seed1001", {500: 16, 1000: 10}, 1000, {500: 80}, {500: 80})
    _fake_run(runs, "sort", "ghcbc_seed1002", {500: 3, 1000: 14}, 1000, {1000: 60}, {1000: 60})
    # the baseline tested on seeds 1000 and 1002 only: the comparison pairs by seed number
    _fake_run(runs, "sort", "act", {500: 2, 1000: 12}, 1000, {1000: 55})
    _fake_run(runs, "sort", "act_seed1002", {500: 9, 1000: 3}, 500, {500: 70})
    cli.main(collect)
    g = json.loads((results / "summary.json").read_text())["sort"]["ghcbc"]
    assert g["comparison"]["per_seed_difference"]["per_seed"] == [35.0, -10.0]  # 90 - 55, 60 - 70
    shutil.rmtree(runs / "sort" / "ghcbc_seed1001")
    shutil.rmtree(runs / "sort" / "ghcbc_seed1002")
    cli.main([*collect, "--forget", "sort/ghcbc/1002"])
    g = json.loads((results / "summary.json").read_text())["sort"]["ghcbc"]
    assert [r["seed"] for r in g["per_seed"]] == [1000, 1001]
    assert not any((results / "test" / "sort" / "ghcbc_seed1002").glob("*.json"))
    assert "seed 1002's run is gone; dropping its record (--forget)" in capsys.readouterr().out
    # seed 1000 trained anew for another length: seed 1001's record belongs to the old training
    shutil.rmtree(runs / "sort" / "ghcbc")
    _fake_run(runs, "sort", "ghcbc", {1000: 12, 2000: 15}, 2000, {2000: 70}, {2000: 70})
    cli.main(collect)
    g = json.loads((results / "summary.json").read_text())["sort"]["ghcbc"]
    assert [r["seed"] for r in g["per_seed"]] == [1000] and g["pooled_test"]["pc_success"] == 70.0
    assert "seed 1000's training command changed" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        cli.main([*collect, "--forget", "sort/ghcbc/seed1001"])
    assert "expected TASK/POLICY or TASK/POLICY/SEED" in capsys.readouterr().err


def test_cameras_are_recorded_rendered_at_evaluation_and_kept_apart(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    data, runs, results = tmp_path / "data", tmp_path / "runs", tmp_path / "results"
    dirs = ["--data-dir", str(data), "--runs-dir", str(runs), "--results-dir", str(results)]
    cli.main(["record", "--tasks", "basketball", "--cameras", "external, wrist", *dirs, "--dry-run", *FAST])
    cmds = _commands(capsys)
    assert len(cmds) == 2 and all("--cameras wrist,external" in c for c in cmds)
    cli.main(["record", "--tasks", "basketball", "--policies", "ghcbc", *dirs, "--dry-run", *FAST])
    (only,) = _commands(capsys)  # GHCBC alone trains on the EE demos: no joint recording
    assert "--action-space ee_pose" in only
    cli.main(["record", "--tasks", "basketball", "--policies", "act", *dirs, "--dry-run", *FAST])
    spaces = [c.split("--action-space ")[1].split()[0] for c in _commands(capsys)]
    assert spaces == ["ee_pose", "joint"]  # the blind floor replays the EE demos whatever is trained
    for space in ("ee_pose", "joint"):
        _recording(data / f"basketball_{space}", cameras=["wrist", "external"])
    run = _fake_run(runs, "basketball", "ghcbc", {600: 1}, 600)
    shutil.rmtree(run / "eval" / "000600")
    cli.main(["evaluate", "--tasks", "basketball", "--policies", "ghcbc", *dirs, "--dry-run",
              "--confirm-episodes", "0", *FAST])  # fmt: skip
    (evaluation,) = _commands(capsys)
    assert "--env.cameras=wrist,external" in evaluation  # what the demos hold, without being told
    with pytest.raises(
        SystemExit, match=r"--cameras wrist: .*basketball_ee_pose was recorded with wrist,external"
    ):
        cli.main(["record", "--tasks", "basketball", "--cameras", "wrist", *dirs, "--dry-run", *FAST])
    for argv, message in (
        (["--cameras", "wrist,top"], "--cameras 'top' is unknown"),
        (["--cameras", "external"], "needs its own --data-dir"),
        (["--cameras", "external", "--data-dir", str(data)], "needs its own --runs-dir"),
    ):
        with pytest.raises(SystemExit):
            cli.main(["record", *argv, "--dry-run", *FAST])
        assert message in capsys.readouterr().err

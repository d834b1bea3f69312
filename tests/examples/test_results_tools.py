"""The results pipeline of examples/reproduce.py: Wilson intervals, best/final, summary schema."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import reproduce
from results_tools import EvalPoint, summarise, wilson_interval


def test_wilson_interval_matches_reference_values() -> None:
    # Reference values from the closed-form Wilson score interval (z = 1.96).
    assert wilson_interval(41, 50) == (69.2, 90.2)
    assert wilson_interval(50, 50) == (92.9, 100.0)
    assert wilson_interval(0, 50) == (0.0, 7.1)
    with pytest.raises(ValueError, match="n=0"):
        wilson_interval(0, 0)


def test_summarise_reports_best_and_final_with_ties_to_the_earlier_step(tmp_path: Path) -> None:
    pts = [EvalPoint(s, 50, k, tmp_path / f"{s}.json") for s, k in [(1500, 30), (500, 10), (1000, 30)]]
    r = summarise(pts, {})
    assert (r["best"], r["best_step"], r["final"]) == (60.0, 1000, 60.0)
    assert r["curve"] == [[500, 20.0], [1000, 60.0], [1500, 60.0]]
    assert r["ci95_best"] == list(wilson_interval(30, 50))
    with pytest.raises(ValueError, match="no evaluated checkpoints"):
        summarise([], {})


def _fake_run(runs: Path, task: str, pol: str, rates: dict[int, int], steps: int) -> None:
    run = runs / task / pol
    for step, n_success in rates.items():
        (run / "eval" / f"{step:06d}").mkdir(parents=True)
        overall = {"pc_success": 100 * n_success / 50, "n_episodes": 50}
        (run / "eval" / f"{step:06d}" / "eval_info.json").write_text(json.dumps({"overall": overall}))
    last = run / "checkpoints" / "last"
    (last / "training_state").mkdir(parents=True)
    (last / "training_state" / "training_step.json").write_text(json.dumps({"step": steps}))
    (last / "pretrained_model").mkdir()
    cfg = {"steps": steps, "batch_size": 8, "save_freq": 500, "num_workers": 1}
    (last / "pretrained_model" / "train_config.json").write_text(json.dumps(cfg))


def test_collect_writes_the_summary_schema_table_and_plot(tmp_path: Path) -> None:
    runs, data, results = tmp_path / "runs", tmp_path / "data", tmp_path / "results"
    for space in ("ee_pose", "joint"):
        (data / f"sort_{space}" / "meta").mkdir(parents=True)
        (data / f"sort_{space}" / "meta" / "info.json").write_text(json.dumps({"total_episodes": 50}))
    _fake_run(runs, "sort", "ghcbc", {500: 10, 1000: 25, 1500: 40}, 1500)
    _fake_run(runs, "sort", "act", {500: 5, 1000: 30, 1500: 20}, 1500)
    _fake_run(runs, "sort", "row2", {1000: 15}, 1000)
    video = runs / "sort" / "ghcbc" / "eval" / "001500" / "videos" / "ghcbc_sawyer_0" / "eval_episode_0.mp4"
    video.parent.mkdir(parents=True)
    video.write_bytes(b"not really an mp4")
    stale = results / "eval" / "basketball" / "act" / "003000.json"  # from a run no longer on disk
    stale.parent.mkdir(parents=True)
    stale.write_text("{}")
    argv = ["collect", "--tasks", "sort", "--policies", "ghcbc", "act", "row2"]
    reproduce.main([*argv, "--runs-dir", str(runs), "--data-dir", str(data), "--results-dir", str(results)])

    summary = json.loads((results / "summary.json").read_text())
    g, a, r2 = summary["sort"]["ghcbc"], summary["sort"]["act"], summary["sort"]["row2"]
    required = {"best", "final", "ci95_best", "n_episodes", "train_steps", "batch_size", "n_demos"}
    assert required | {"eval_seeds", "command", "date"} <= g.keys()
    assert (g["best"], g["final"], g["train_steps"], g["n_demos"]) == (80.0, 80.0, 1500, 50)
    assert (a["best"], a["best_step"], a["final"]) == (60.0, 1000, 40.0)
    assert g["eval_seeds"] == "100000..100049"
    # The recorded command is the one a user types: same steps/batch, the run's own output dir.
    assert g["command"].startswith("lerobot-train ") and "--steps=1500" in g["command"]
    assert "--policy.type=act" in a["command"] and "sort_joint" in a["command"]
    assert "--policy.pose_input=joint" in r2["command"] and r2["train_steps"] == 1000

    table = (results / "table.md").read_text()
    assert "| sort | 80 | 60 | 80 | 40 |" in table  # headline: GHCBC vs ACT, best and final
    assert "Mean GHCBC − ACT over 1 task(s): +20.0 points (best), +40.0 points (final)" in table
    # Ablation read at the common step (1000): ghcbc 50, act 60, row2 30.
    assert "| 1 (act) | joint | joint | CVAE (LeRobot ACT) | 60 | 40 | 60 | 1500 | 70 |" in table
    assert "| 2 (row2) | joint | EE | CVAE | 30 | 30 | 30 | 1000 | 74 |" in table
    assert "| 7 (ghcbc) |" in table and "| 50 | 1500 | 96 |" in table
    assert (results / "sort_success_vs_step.png").stat().st_size > 1000
    # Collecting with a narrower --tasks/--policies must not drop results already on disk.
    reproduce.main(["collect", "--tasks", "push_button", "--policies", "act", "--runs-dir", str(runs),
                    "--data-dir", str(data), "--results-dir", str(results)])  # fmt: skip
    again = json.loads((results / "summary.json").read_text())
    assert {n: r["best"] for n, r in again["sort"].items()} == {"ghcbc": 80.0, "act": 60.0, "row2": 30.0}
    # Every number is backed by a copy of its eval_info.json inside results/.
    copied = results / "eval" / "sort" / "act" / "001000.json"
    assert json.loads(copied.read_text())["overall"]["pc_success"] == 60.0
    assert (results / "videos" / "sort_ghcbc_step1500.mp4").read_bytes() == b"not really an mp4"
    assert g["video"].endswith("results/videos/sort_ghcbc_step1500.mp4") and "video" not in a
    assert not stale.exists()
    assert len(a["eval_info"]) == 3 and a["eval_info"][1].endswith("results/eval/sort/act/001000.json")


def test_collect_with_nothing_evaluated_writes_nothing(tmp_path: Path) -> None:
    reproduce.main(["collect", "--runs-dir", str(tmp_path / "runs"), "--results-dir", str(tmp_path / "res")])
    assert not (tmp_path / "res").exists()


def test_train_dry_run_uses_equal_budgets_and_the_matching_datasets(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    argv = ["train", "--tasks", "basketball", "--steps", "700", "--batch-size", "4", "--dry-run"]
    reproduce.main([*argv, "--runs-dir", str(tmp_path / "runs")])
    cmds = [line for line in capsys.readouterr().out.splitlines() if line.startswith("+ ")]
    assert len(cmds) == 2  # ghcbc and act; ablation rows are sorting-only
    ghcbc, act = (c for c in cmds)
    for c in (ghcbc, act):
        assert "--steps=700" in c and "--batch_size=4" in c
    assert "--policy.type=ghcbc" in ghcbc and "basketball_ee_pose" in ghcbc
    assert "--policy.type=act" in act and "basketball_joint" in act


@pytest.mark.parametrize("flag", ["--steps", "--eval-episodes", "--batch-size"])
def test_bad_budgets_are_refused_by_name(flag: str, capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit):
        reproduce.parse_args(["train", flag, "0"])
    assert f"{flag} must be > 0, got 0" in capsys.readouterr().err


def test_evaluate_selects_checkpoints_and_skips_finished_ones(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    runs = tmp_path / "runs"
    for step in (500, 1000, 1500):
        model = runs / "sort" / "act" / "checkpoints" / f"{step:06d}" / "pretrained_model"
        model.mkdir(parents=True)
        (model / "model.safetensors").write_bytes(b"")
    (runs / "sort" / "act" / "eval" / "001500").mkdir(parents=True)
    (runs / "sort" / "act" / "eval" / "001500" / "eval_info.json").write_text("{}")
    base = ["evaluate", "--tasks", "sort", "--policies", "act", "--runs-dir", str(runs), "--dry-run"]

    reproduce.main(base)
    cmds = [c for c in capsys.readouterr().out.splitlines() if c.startswith("+ ")]
    assert [("000500" in c, "001000" in c) for c in cmds] == [(True, False), (False, True)]  # 1500 is done
    assert all("--env.action_space=joint" in c and "--seed=100000" in c for c in cmds)

    reproduce.main([*base, "--eval-steps", "1000"])
    cmds = [c for c in capsys.readouterr().out.splitlines() if c.startswith("+ ")]
    assert len(cmds) == 1 and "checkpoints/001000/pretrained_model" in cmds[0]

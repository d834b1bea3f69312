"""The robustness command on a tiny checkpoint: real lerobot-eval runs, same seeds per condition, failure
categories from the env's outcome log matched to lerobot-eval's episodes (issue 13 items 1 and 2)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

from lerobot_ghcbc.envs.outcomes import FAILURE_CATEGORIES, OUTCOMES_FILE
from lerobot_ghcbc.evaluation.failures import failure_counts
from lerobot_ghcbc.evaluation.robustness import CONDITIONS, applies, main

SEED = 100000
# Inference overrides reach lerobot-eval's policy config (experiments/sweeps/inference_variants.sh): chunks of 2
# are refused unless ensembling is switched off in the same call.
EXTRA = ["--env.episode_length=4", "--policy.temporal_ensemble_coeff=null", "--policy.n_action_steps=2"]


@pytest.mark.slow
def test_suite_writes_results_and_table(checkpoint, tmp_path: Path) -> None:
    ckpt = checkpoint("ghcbc", "ee_pose", (32, 40), "push_button")
    output, evals = tmp_path / "results" / "robustness.json", tmp_path / "evals"
    # 3 episodes in batches of 2 (async workers share the log; lerobot-eval drops the 4th episode).
    rc = main([
        "--policy-path", str(ckpt), "--task", "push_button", "--label", "tiny", "--n-episodes", "3",
        "--seed", str(SEED), "--batch-size", "2", "--device", "cpu", "--conditions", "default", "dimmer",
        "--output", str(output), "--eval-root", str(evals), "--", *EXTRA,
    ])  # fmt: skip
    assert rc == 0
    entry = json.loads(output.read_text())["tiny"]["push_button"]
    assert (entry["seed"], entry["n_episodes"]) == (SEED, 3)
    assert entry["lerobot_eval_args"] == EXTRA
    for condition in ("default", "dimmer"):
        row = entry["conditions"][condition]
        assert row["n_episodes"] == 3 and row["pc_success"] == 0.0  # 4 steps cannot press the button
        assert list(row["failures"]) == list(FAILURE_CATEGORIES["push_button"])
        assert sum(row["failures"].values()) == 3
        assert row["timeout_over_goal"] is None  # push_button has no goal to carry to
        eval_dir = Path(row["eval_dir"])
        assert failure_counts(eval_dir) == row["failures"]
        assert failure_counts(json.loads((eval_dir / "eval_info.json").read_text())) == row["failures"]
        lines = [json.loads(line) for line in (eval_dir / OUTCOMES_FILE).read_text().splitlines()]
        assert sorted(r["seed"] for r in lines) == [SEED, SEED + 1, SEED + 2, SEED + 3]
        assert {r["lighting"] for r in lines} == {"dimmer" if condition == "dimmer" else "default"}
        assert {tuple(r["image_size"]) for r in lines} == {(32, 40)}  # rendered at the checkpoint's size
    table = output.with_suffix(".md").read_text()
    assert f"| tiny | push_button | {SEED}.. | 3 | 0 | " in table


def test_conditions_that_change_nothing_are_skipped() -> None:
    assert not applies("unseen_colours", "basketball")
    assert all(applies(name, "sort") for name in CONDITIONS)
    assert CONDITIONS["default"] == {} and next(iter(CONDITIONS)) == "default"


def test_the_table_marks_what_does_not_apply_apart_from_what_was_not_measured() -> None:
    from lerobot_ghcbc.evaluation.robustness import table

    # A basketball suite split over calls with --conditions never writes an unseen_colours row.
    entry = {"seed": SEED, "n_episodes": 20, "conditions": {"default": {"pc_success": 75.0}}}
    (row,) = [line for line in table({"x": {"basketball": entry}}).splitlines() if line.startswith("| x ")]
    cells = [c.strip() for c in row.strip("|").split("|")][4:]
    assert cells[0] == "75" and cells[list(CONDITIONS).index("unseen_colours")] == "n/a"
    assert cells[list(CONDITIONS).index("dimmer")] == ""  # applies, not measured yet


def test_bad_condition_is_a_usage_error(checkpoint, capsys: pytest.CaptureFixture) -> None:
    ckpt = checkpoint("ghcbc", "ee_pose")
    assert main(["--policy-path", str(ckpt), "--task", "push_button", "--conditions", "fog"]) == 2
    assert "--conditions 'fog' is unknown" in capsys.readouterr().err


def test_a_rerun_keeps_measured_conditions_and_a_new_checkpoint_replaces_the_entry(
    checkpoint, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An interrupted suite goes on where it stopped; another checkpoint under the same label never
    keeps the rows of the old one."""
    from lerobot_ghcbc.evaluation import robustness

    ran: list[str] = []

    def fake_eval(cmd: list[str], **_: object) -> object:
        out = Path(next(a for a in cmd if a.startswith("--output_dir=")).split("=", 1)[1])
        ran.append(out.name)
        return type("Done", (), {"returncode": 0, "stderr": ""})()

    def fake_outcomes(out: Path) -> dict:
        episodes = [{"seed": SEED, "outcome": "success", "steps": 3}]
        return {
            "overall": {"pc_success": 100.0, "n_episodes": 1},
            "ghcbc_outcomes": {"failures": {}, "timeout_over_goal": None, "episodes": episodes},
        }

    monkeypatch.setattr(robustness.subprocess, "run", fake_eval)
    monkeypatch.setattr(robustness, "attach_outcomes", fake_outcomes)
    ckpt = checkpoint("ghcbc", "ee_pose")
    other = Path(shutil.copytree(ckpt, tmp_path / "other" / "pretrained_model"))
    output, evals = tmp_path / "robustness.json", tmp_path / "evals"

    def suite(path: Path, conditions: list[str]) -> dict:
        return robustness.run_suite(path, "tiny", "push_button", 1, SEED, output, evals, conditions)

    suite(ckpt, ["default"])
    entry = suite(ckpt, ["default", "dimmer"])
    assert ran == ["default", "dimmer"]  # default was kept from the first call
    assert entry["conditions"]["dimmer"]["episodes"] == [{"seed": SEED, "outcome": "success", "steps": 3}]
    assert not list(tmp_path.glob("*.tmp"))  # written whole
    entry = suite(other, ["dimmer"])
    assert ran == ["default", "dimmer", "dimmer"] and list(entry["conditions"]) == ["dimmer"]
    assert json.loads(output.read_text())["tiny"]["push_button"]["checkpoint"] == str(other)


def test_two_suites_side_by_side_keep_each_others_rows(
    checkpoint, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Each write merges into the file as it is on disk: a suite that started before another's
    later conditions were written never writes back the stale copy it read at start."""
    from lerobot_ghcbc.evaluation import robustness

    output, evals = tmp_path / "robustness.json", tmp_path / "evals"
    ckpt = checkpoint("ghcbc", "ee_pose")

    meanwhile = ["a", "dimmer"]  # the other call's label and the condition it writes during an eval

    def other_suite_writes() -> None:
        data = json.loads(output.read_text())
        label, condition = meanwhile
        data[label]["push_button"]["conditions"][condition] = {"pc_success": 40.0, "n_episodes": 1}
        output.write_text(json.dumps(data))

    def fake_eval(cmd: list[str], **_: object) -> object:
        other_suite_writes()
        return type("Done", (), {"returncode": 0, "stderr": ""})()

    def fake_outcomes(out: Path) -> dict:
        return {
            "overall": {"pc_success": 100.0, "n_episodes": 1},
            "ghcbc_outcomes": {"failures": {}, "timeout_over_goal": None, "episodes": []},
        }

    a = {"checkpoint": "x", "seed": SEED, "n_episodes": 1, "conditions": {"default": {"pc_success": 50.0}}}
    output.write_text(json.dumps({"a": {"push_button": a}}))
    monkeypatch.setattr(robustness.subprocess, "run", fake_eval)
    monkeypatch.setattr(robustness, "attach_outcomes", fake_outcomes)
    robustness.run_suite(ckpt, "b", "push_button", 1, SEED, output, evals, ["default"])
    data = json.loads(output.read_text())
    assert set(data["a"]["push_button"]["conditions"]) == {"default", "dimmer"}  # a's later row kept
    assert data["b"]["push_button"]["conditions"]["default"]["pc_success"] == 100.0
    assert "| a | push_button |" in output.with_suffix(".md").read_text()
    # Two calls of one label splitting the conditions: each keeps the rows the other writes meanwhile.
    meanwhile[:] = ["b", "brighter"]
    entry = robustness.run_suite(ckpt, "b", "push_button", 1, SEED, output, evals, ["dimmer"])
    assert set(entry["conditions"]) == {"default", "brighter", "dimmer"}
    assert set(json.loads(output.read_text())["b"]["push_button"]["conditions"]) == {
        "default",
        "brighter",
        "dimmer",
    }
    # Another checkpoint under the label is another measurement: it replaces the entry, merges nothing.
    other = Path(shutil.copytree(ckpt, tmp_path / "other" / "pretrained_model"))
    entry = robustness.run_suite(other, "b", "push_button", 1, SEED, output, evals, ["dimmer"])
    assert list(entry["conditions"]) == ["dimmer"]

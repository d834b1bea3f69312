"""experiments/sweeps/history.sh's own logic (no training): what it runs for each stage."""

from __future__ import annotations

import shlex
import shutil
from pathlib import Path

import pytest

from tests.experiments.sweep_helpers import REPO, run_sweep


def test_the_latent_stage_keeps_a_gone_runs_readings_and_measures_the_others(tmp_path: Path) -> None:
    results = REPO / "results" / "history" / "basketball_free9.9_beta10_steps1"  # a tag no run uses
    assert not results.exists()
    try:
        results.mkdir(parents=True)
        (results / "latent_usage.json").write_text("{}")  # seed 1000 measured before its run was lost
        done, calls = run_sweep(
            "history.sh", tmp_path, STAGES="latent", SEEDS="1000 1001", FREE_NATS="9.9", STEPS="1"
        )
        assert done.returncode == 0, done.stderr
        assert "keeping results/history/basketball_free9.9_beta10_steps1/latent_usage.json" in done.stdout
        (argv,) = calls
        call = shlex.join(argv)
        assert "experiments.diagnostics.latent_usage" in call and "/basketball/ghcbc_seed1001 " in call
        assert call.endswith(f"--output {results.relative_to(REPO)}/latent_usage_seed1001.json")
    finally:
        shutil.rmtree(results, ignore_errors=True)


@pytest.mark.parametrize("history", ["cache", "EXACT"])
def test_a_bad_history_fails_in_one_line_before_running_anything(tmp_path: Path, history: str) -> None:
    done, calls = run_sweep("history.sh", tmp_path, HISTORY=history)
    assert done.returncode == 2 and calls == []
    assert done.stderr.strip().splitlines() == [
        f"history.sh: HISTORY={history} is not cached or exact; set HISTORY=cached or HISTORY=exact"
    ]


def test_warmup_and_norm_name_the_run_and_reach_the_policy(tmp_path: Path) -> None:
    done, calls = run_sweep(
        "history.sh",
        tmp_path,
        STAGES="train",
        FREE_NATS="0",
        BETA="0.1",
        WARMUP="3000",
        NORM="frozen_batch_norm",
    )
    assert done.returncode == 0, done.stderr
    (argv,) = calls
    call = shlex.join(argv)
    tag = "history/basketball_free0_beta0.1_steps15000_warmup3000_frozen_batch_norm"
    assert f"--runs-dir outputs/{tag} " in call and f"--results-dir results/{tag} " in call
    for flag in (
        "kl_warmup_steps=3000",
        "backbone_norm=frozen_batch_norm",
        "kl_weight=0.1",
        "kl_free_nats=0",
    ):
        assert f"--policy-flag {flag}" in call
    (tmp_path / "plain").mkdir()
    done, calls = run_sweep("history.sh", tmp_path / "plain", STAGES="train")
    assert "warmup" not in shlex.join(calls[0]) and "backbone_norm" not in shlex.join(calls[0])


def test_a_bad_warmup_fails_in_one_line_before_running_anything(tmp_path: Path) -> None:
    done, calls = run_sweep("history.sh", tmp_path, WARMUP="3e3")
    assert done.returncode == 2 and calls == []
    assert done.stderr.strip().splitlines() == [
        "history.sh: WARMUP=3e3 is not a whole number of steps; set e.g. WARMUP=3000 (0: none)"
    ]


def test_prior_test_0_leaves_the_z0_tests_out_and_a_bad_value_fails_in_one_line(tmp_path: Path) -> None:
    done, calls = run_sweep("history.sh", tmp_path, STAGES="test", PRIOR_TEST="0")
    assert done.returncode == 0, done.stderr
    assert calls[0][:3] == ["-m", "experiments.reproduce", "test"] and "--no-prior-test" in calls[0]
    (tmp_path / "default").mkdir()
    done, calls = run_sweep("history.sh", tmp_path / "default", STAGES="test")
    assert "--no-prior-test" not in calls[0]
    (tmp_path / "bad").mkdir()
    done, calls = run_sweep("history.sh", tmp_path / "bad", STAGES="test", PRIOR_TEST="no")
    assert done.returncode == 2 and calls == []
    assert done.stderr.strip().splitlines() == [
        "history.sh: PRIOR_TEST=no is not 0 or 1; set PRIOR_TEST=0 to leave the z = 0 tests out"
    ]


def test_the_empty_stage_reads_the_runs_summary_and_refuses_in_one_line_without_a_test(
    tmp_path: Path,
) -> None:
    done, calls = run_sweep("history.sh", tmp_path, STAGES="empty", FREE_NATS="0", BETA="0")
    assert done.returncode == 2
    (summary_read,) = calls
    assert summary_read[:2] == ["-", "results/history/basketball_free0_beta0_steps15000/summary.json"]
    assert done.stderr.strip().splitlines() == [
        "empty_history.sh: no tested checkpoint of seed 1000 in "
        "results/history/basketball_free0_beta0_steps15000/summary.json; run the test and collect stages first"
    ]
    done, calls = run_sweep("empty_history.sh", tmp_path, RUNS="")
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1
    assert "RUNS=<unset>" in done.stderr and calls == [summary_read]  # nothing new ran

"""The recipe sweep's speed measurement, without training anything."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from experiments.sweeps import recipe_sweep


def test_time_alone_works_on_a_fresh_machine_and_averages_logged_windows_after_the_first(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    runs = tmp_path / "outputs" / "recipe"  # not there yet, as on a fresh clone
    monkeypatch.setattr(recipe_sweep, "RUNS", runs)
    seen: list[list[str]] = []

    def fake_train(cmd: list[str], stdout, **_: object) -> subprocess.CompletedProcess:
        seen.append(cmd)
        for step, updt in ((25, 0.9), (50, 0.4), (75, 0.5)):  # the first window is warm-up
            stdout.write(f"step:{step} smpl:1 loss:1 updt_s:{updt} data_s:0.1\n")
        return subprocess.CompletedProcess(cmd, 0)

    monkeypatch.setattr(recipe_sweep.subprocess, "run", fake_train)
    recipe_sweep.time_alone(
        "T_recipe_800_batch4", recipe_sweep.VARIANTS["T_recipe_800_batch4"], "cpu", steps=75
    )
    (cmd,) = seen
    assert (
        "--steps=75" in cmd
        and "--batch_size=4" in cmd
        and f"--output_dir={runs / 'T_recipe_800_batch4.timing'}" in cmd
    )
    timing = json.loads((runs / "T_recipe_800_batch4.timing.json").read_text())
    assert timing["seconds_per_step"] == pytest.approx(0.55) and timing["steps"] == 75
    # collect keeps every speed measured alone in results/recipe.json, trained or not
    monkeypatch.setattr(recipe_sweep, "REPO", tmp_path)
    (tmp_path / "results").mkdir()  # the repo's results/ is committed
    monkeypatch.setattr(recipe_sweep, "plot", lambda entries, path: None)
    recipe = json.loads(recipe_sweep.collect().read_text())
    assert recipe["variants"] == [] and recipe["timings"]["T_recipe_800_batch4"][
        "seconds_per_step"
    ] == pytest.approx(0.55)


def test_collect_keeps_superseded_timings_and_a_fresh_run_uses_the_committed_speed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    runs, results = tmp_path / "outputs" / "recipe", tmp_path / "results"
    runs.mkdir(parents=True)
    results.mkdir()
    monkeypatch.setattr(recipe_sweep, "RUNS", runs)
    monkeypatch.setattr(recipe_sweep, "REPO", tmp_path)
    monkeypatch.setattr(recipe_sweep, "plot", lambda entries, path: None)
    earlier = {"seconds_per_step": 0.443, "steps": 100, "date": "2026-12-19T20:00:00"}
    later = {"seconds_per_step": 0.341, "steps": 100, "date": "2026-12-19T23:30:00"}
    (results / "recipe.json").write_text(
        json.dumps({"variants": [], "timings": {"T_recipe_800_batch4": earlier}})
    )
    (runs / "T_recipe_800_batch4.timing.json").write_text(json.dumps(later))
    recipe = json.loads(recipe_sweep.collect().read_text())
    assert recipe["timings"]["T_recipe_800_batch4"] == later
    assert recipe["timings_superseded"] == [{"name": "T_recipe_800_batch4", **earlier}]
    # this machine's older timing file never replaces a newer committed one
    (runs / "T_recipe_800_batch4.timing.json").write_text(json.dumps(earlier))
    again = json.loads(recipe_sweep.collect().read_text())
    assert again["timings"]["T_recipe_800_batch4"] == later and len(again["timings_superseded"]) == 1
    # a run trained here whose speed was timed on an earlier session: the committed speed counts
    (runs / "T_recipe_800_batch4.timing.json").unlink()
    info = runs / "T_recipe_800_batch4" / "eval" / "000400" / "eval_info.json"
    info.parent.mkdir(parents=True)
    info.write_text(json.dumps({"overall": {"n_episodes": 20, "pc_success": 50.0}}))
    entry = recipe_sweep.summarise(
        "T_recipe_800_batch4", recipe_sweep.VARIANTS["T_recipe_800_batch4"], again["timings"]
    )
    assert entry["seconds_per_step"] == 0.341 and entry["curve"][0]["cpu_minutes"] == round(
        400 * 0.341 / 60, 2
    )
    assert entry["seconds_per_step_measured"].startswith("alone")


def test_time_only_a_second_seed_times_its_base(monkeypatch: pytest.MonkeyPatch) -> None:
    timed: list[str] = []
    monkeypatch.setattr(recipe_sweep, "time_alone", lambda name, spec, device: timed.append(name))
    monkeypatch.setattr(recipe_sweep, "collect", lambda: Path("results/recipe.json"))
    recipe_sweep.main(
        ["--time", "--device", "cpu", "--only", "U_recipe_300_batch16_seed1001", "U_recipe_300_batch16"]
    )
    assert timed == ["U_recipe_300_batch16"]

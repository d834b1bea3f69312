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

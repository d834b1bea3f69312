"""The statistics that decide a comparison (experiments/reproduce/stats.py)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from experiments.docs import p_text
from experiments.reproduce import stats
from experiments.reproduce.results import EvalPoint


def _eval(path: Path, outcomes: dict[int, str]) -> Path:
    episodes = [{"seed": s, "outcome": o} for s, o in outcomes.items()]
    n_ok = sum(o == "success" for o in outcomes.values())
    info = {
        "overall": {"n_episodes": len(outcomes), "pc_success": 100 * n_ok / len(outcomes)},
        "per_task": [{"metrics": {"successes": [o == "success" for o in outcomes.values()]}}],
        "ghcbc_outcomes": {"episodes": episodes},
    }
    path.write_text(json.dumps(info))
    return path


def _point(step: int, k: int, n: int) -> EvalPoint:
    return EvalPoint(step=step, n_episodes=n, n_success=k, eval_info=Path(f"{step}.json"))


def test_mcnemar_matches_the_exact_binomial() -> None:
    assert stats.mcnemar_exact(0, 0) == 1.0
    assert stats.mcnemar_exact(0, 6) == pytest.approx(2 / 64)  # all 6 discordant one way
    assert stats.mcnemar_exact(6, 0) == stats.mcnemar_exact(0, 6)
    assert stats.mcnemar_exact(3, 3) == 1.0
    assert stats.mcnemar_exact(2, 10) == pytest.approx(0.0386, abs=1e-4)


def test_pairing_goes_by_seed_not_by_position(tmp_path: Path) -> None:
    a = _eval(tmp_path / "a.json", {200000: "success", 200001: "success", 200002: "no_grasp"})
    b = _eval(tmp_path / "b.json", {200002: "success", 200001: "success", 200000: "timeout"})
    effect = stats.history_effect(a, b)
    assert effect["discordant"] == [1, 1] and effect["n_episodes"] == 3
    assert effect["pc_encoder_z"] == effect["pc_zero_z"] == pytest.approx(66.7)
    c = _eval(tmp_path / "c.json", {7: "success"})
    with pytest.raises(ValueError, match="share no episode seed"):
        stats.paired(a, c)


def test_flags_without_seeds_need_the_first_seed(tmp_path: Path) -> None:
    path = tmp_path / "old.json"
    path.write_text(json.dumps({"per_task": [{"metrics": {"successes": [True, False]}}]}))
    with pytest.raises(ValueError, match="first_seed"):
        stats.episode_successes(path)
    assert stats.episode_successes(path, first_seed=100) == {100: True, 101: False}


def test_pooling_adds_episodes_and_seed_differences_count_seeds() -> None:
    assert stats.pooled([_point(1, 45, 50), _point(2, 40, 50)]) == {
        "pc_success": 85.0,
        "ci95": [76.7, 90.7],
        "n_episodes": 100,
    }
    agree = stats.seed_difference([20.0, 15.0, 25.0])
    assert agree["same_sign"] and agree["mean"] == 20.0
    assert agree["ci95"][0] > 0  # 20 +- 4.303 * 5 / sqrt(3)
    split = stats.seed_difference([30.0, -5.0, 5.0])
    assert not split["same_sign"] and split["ci95"][0] < 0 < split["ci95"][1]


def test_selection_is_confirmed_on_more_episodes() -> None:
    val = [_point(1000, 10, 20), _point(2000, 16, 20), _point(3000, 16, 20), _point(4000, 15, 20)]
    assert stats.confirm_candidates(val) == [2000, 3000, 4000]
    confirmed = {2000: _point(2000, 35, 50), 3000: _point(3000, 41, 50), 4000: _point(4000, 41, 50)}
    assert stats.select_confirmed(val, confirmed).step == 3000  # ties: the earlier
    assert stats.select_confirmed(val, {}).step == 2000


def test_the_plateau_can_fail() -> None:
    chosen = _point(3000, 40, 50)  # 80 %, interval 67-89
    flat = [
        _point(s, k, 20) for s, k in ((1000, 2), (2000, 15), (3000, 16), (4000, 16), (5000, 15), (6000, 16))
    ]
    assert stats.plateaued(flat, chosen)
    rising = [
        _point(s, k, 20) for s, k in ((1000, 0), (2000, 2), (3000, 5), (4000, 8), (5000, 10), (6000, 19))
    ]
    assert not stats.plateaued(rising, chosen)  # still rising past the chosen one
    fell = [_point(s, k, 20) for s, k in ((1000, 0), (2000, 16), (3000, 16), (4000, 8), (5000, 6), (6000, 5))]
    assert not stats.plateaued(fell, chosen)
    assert not stats.plateaued(flat[:2], chosen)  # too few checkpoints to say


def test_a_tiny_p_value_is_stored_with_its_digits_and_printed_as_a_bound() -> None:
    p = stats.mcnemar_exact(56, 0)  # 2 * 0.5**56
    assert stats.p_stored(p) == 2.78e-17 and stats.p_stored(0.41866) == 0.419
    assert stats.p_stored(1.0) == 1.0
    assert p_text(stats.p_stored(p)) == "< 0.001" and p_text(0.0654) == "0.065" and p_text(1.0) == "1.000"

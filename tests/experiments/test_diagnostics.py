"""The lab's diagnostics (experiments/diagnostics): the sort box-visibility projection agrees with MuJoCo's rendering; the
action-lead check finds demo rests and still video stretches; the latent-usage report measures the KL and what z changes."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from experiments.diagnostics import action_lead, condition_frames, gripper_trace, latent_usage, paired_test
from experiments.diagnostics import target_visibility as visibility

from lerobot_ghcbc.constants import WRIST_CAMERA
from lerobot_ghcbc.envs.sawyer_env import SawyerEnv
from tests.policy.policy_helpers import TINY, dataset_config, make_dataset


def _dominant(pixel: np.ndarray, channel: int) -> bool:
    others = np.delete(pixel, channel)
    return bool((pixel[channel] > others + 30).all())


def test_projected_box_and_block_land_on_their_colours():
    env = SawyerEnv(task="sort", action_space="joint")
    try:
        checked = 0
        for seed in range(4):
            obs, _ = env.reset(seed=seed)
            image = obs["pixels"][WRIST_CAMERA].astype(int)
            cam = env.model.camera(WRIST_CAMERA).id
            pos, mat = env.data.cam_xpos[cam], env.data.cam_xmat[cam].reshape(3, 3)
            fovy = float(env.model.cam_fovy[cam])
            state = env.privileged_state()
            # the blue box's floor and the red target block's top face
            points = np.stack(
                [state["target_box_pos"] + [0, 0, 0.006], state["target_block_pos"] + [0, 0, 0.02]]
            )
            pixels = visibility.project(points, pos, mat, fovy)
            for (col, row, _), seen, channel in zip(
                pixels, visibility.in_view(points, pos, mat, fovy), (2, 0), strict=True
            ):
                if seen:
                    checked += 1
                    pixel = image[int(row), int(col)]
                    assert _dominant(pixel, channel), (
                        f"seed {seed}: ({col:.0f}, {row:.0f}) is {pixel.tolist()}"
                    )
        assert checked >= 4
    finally:
        env.close()


def test_points_behind_or_beside_the_camera_are_out_of_view():
    pos, mat = np.zeros(3), np.eye(3)  # looking along -z
    points = np.array([[0, 0, -1.0], [0, 0, 1.0], [5.0, 0, -1.0], [0, 5.0, -1.0]])
    assert visibility.in_view(points, pos, mat, 75.0).tolist() == [True, False, False, False]


def test_rest_runs_skip_turnarounds_shorter_than_min_run():
    lead = np.array([0.2, 2.0, 6.0, 60.0, 6.0, 1.0, 1.0, 1.0, 1.0, 5.0, 0.0, 0.0])
    assert action_lead.rest_runs(lead, rest_mm=3.0, min_run=3) == [(5, 9)]
    assert action_lead.rest_runs(lead, rest_mm=3.0, min_run=2) == [(0, 2), (5, 9), (10, 12)]


def test_motion_finds_the_still_start_and_when_the_scene_moves():
    frames = np.zeros((40, 8, 8), dtype=np.uint8)
    frames[20:] = (np.arange(20, 40) * 5)[:, None, None]  # still for 20 frames, then changing
    moving_later = action_lead.motion(frames, stride=5, still=0.05)
    assert moving_later["longest_still_from"] == 0
    assert moving_later["longest_still_steps"] == 20
    assert moving_later["still_share"] == round(15 / 35, 3)
    assert not moving_later["never_leaves_start"]
    stalled = action_lead.motion(np.zeros((40, 8, 8), dtype=np.uint8), stride=5, still=0.05)
    assert stalled["never_leaves_start"] and stalled["still_share"] == 1.0
    too_short = action_lead.motion(np.zeros((5, 8, 8), dtype=np.uint8), stride=5, still=0.05)
    assert too_short["still_share"] is None and not too_short["never_leaves_start"]


def test_open_offset_is_the_first_step_below_the_open_threshold():
    assert gripper_trace.open_offset(np.array([1.0, 0.9, 0.45, 0.39, 0.0])) == 3
    assert gripper_trace.open_offset(np.array([1.0, 0.41, 0.6])) is None


def test_summary_of_a_hover_that_keeps_postponing_the_opening():
    # Grasp at step 2, over the goal from step 5; every chunk over the goal plans the opening 4
    # steps ahead, so the sent command never opens: a hover.
    n = 12
    steps = [
        {
            "ee_xyz": [0.001 * i, 0.0, 0.3],
            "goal_xyz": [0.0, 0.0, 0.25],
            "held": i >= 2,
            "over_goal": i >= 5,
            "chunk_min": 0.0 if i >= 5 else 1.0,
            "chunk_open_at": 4 if i >= 5 else None,
            "g_ref": 1.0,
        }
        for i in range(n)
    ]
    sent = np.ones(n)
    e = gripper_trace.summarise(7, steps, sent)
    assert (e["grasp_step"], e["first_over_goal_step"], e["steps_over_goal"]) == (2, 5, 7)
    assert e["sent_open_step"] is None
    assert e["steps_over_goal_planning_open"] == 7 and e["median_planned_open_offset"] == 4.0
    assert e["median_moved_mm_over_goal"] == 1.0
    sent[9:] = 0.2  # the ensemble lets it open at step 9
    opened = gripper_trace.summarise(7, steps, sent)
    assert opened["sent_open_step"] == 9 and opened["tcp_to_goal_mm_at_open"] == [9.0, 0.0, 50.0]
    assert e["tcp_to_goal_mm_at_open"] == [11.0, 0.0, 50.0]  # never opened: the last step


def test_aggregate_counts_hovers_and_the_offset_at_the_opening():
    def episode(outcome, moved, offset, plan):
        return {
            "outcome": outcome,
            "first_over_goal_step": None if offset is None else 100,
            "median_moved_mm_over_goal": moved,
            "tcp_to_goal_mm_at_open": offset,
            "median_planned_open_offset": plan,
        }

    episodes = [
        episode("success", 8.0, [3.0, -4.0, 60.0], 10.0),
        episode("timeout", 0.4, [30.0, -40.0, 65.0], 18.0),
        episode("missed_hoop", 0.7, [-6.0, 8.0, 62.0], None),
        episode("no_grasp", None, None, None),
    ]
    s = gripper_trace.aggregate(episodes)
    assert (s["n_episodes"], s["n_reached_goal"], s["n_hovering"]) == (4, 3, 2)
    assert s["hovering_outcomes"] == {"timeout": 1, "missed_hoop": 1}
    assert s["median_xy_distance_mm_at_open"] == 10.0  # 5, 10, 50 mm
    assert s["median_planned_open_offset_hovering"] == 18.0
    assert s["median_planned_open_offset_successes"] == 10.0
    assert gripper_trace.aggregate(episodes[-1:]) == {"n_episodes": 1, "n_reached_goal": 0}


def _checkpoint(run: Path, dataset, mu_bias: float, weight_std: float = 0.0) -> None:
    """A tiny GHCBC checkpoint whose HC encoder says mu = `mu_bias` for every history, or, with
    `weight_std` > 0, a mu that depends on the history."""
    from lerobot.policies.factory import make_pre_post_processors

    from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy

    torch.manual_seed(0)
    config = dataset_config(dataset)
    policy = GHCBCPolicy(config)
    head = policy.model.latent_output_proj
    with torch.no_grad():
        head.weight.normal_(0.0, weight_std)
        if weight_std == 0:
            head.weight.zero_()
        head.weight[config.latent_dim :] = 0.0  # sigma = 1 whatever the history
        head.bias.zero_()
        head.bias[: config.latent_dim] = mu_bias  # mu; 2 log sigma = 0 (sigma = 1)
    model = run / "checkpoints" / "000001" / "pretrained_model"
    policy.save_pretrained(model)
    for processor in make_pre_post_processors(config, dataset_stats=dataset.meta.stats):
        processor.save_pretrained(model)


@pytest.mark.slow
@pytest.mark.parametrize("mu_bias", [0.0, 2.0])
def test_latent_usage_reports_the_kl_and_what_z_changes_in_the_chunk(tmp_path: Path, mu_bias: float) -> None:
    dataset = make_dataset(tmp_path / "dataset")
    run = tmp_path / "run"
    _checkpoint(run, dataset, mu_bias)
    out = tmp_path / "usage.json"
    latent_usage.main(
        ["--run", str(run), "--root", str(dataset.root), "--samples", "8", "--output", str(out)]
    )
    (row,) = json.loads(out.read_text())["checkpoints"]
    assert row["step"] == 1 and len(row["kl_per_dim"]) == TINY["latent_dim"]
    if mu_bias == 0:  # the prior itself: nothing to read, nothing changes
        assert row["kl_total"] == 0 and row["active_dims"] == 0
        assert row["action_change"] == 0 and row["l1_encoder_z"] == row["l1_zero_z"]
        assert row["action_change_sampled"] > 1e-3  # sigma = 1: the sampled z still moves the chunk
    else:  # KL(N(2, 1) || N(0, 1)) = 2 nats per dimension, and the decoder sees the difference
        assert row["kl_per_dim"] == pytest.approx([2.0] * len(row["kl_per_dim"]), abs=1e-3)
        assert row["active_dims"] == len(row["kl_per_dim"])
        assert row["action_change"] > 1e-3 and row["l1_encoder_z"] != row["l1_zero_z"]
    # mu is the same for every history, so another sample's history changes nothing
    assert row["action_change_shuffled"] == 0 and row["l1_shuffled_history"] == row["l1_encoder_z"]


def test_latent_usage_sees_a_mu_that_reads_the_history_change_with_another_samples_history(
    tmp_path: Path,
) -> None:
    dataset = make_dataset(tmp_path / "dataset")
    run = tmp_path / "run"
    _checkpoint(run, dataset, 0.0, weight_std=1.0)
    out = tmp_path / "usage.json"
    latent_usage.main(
        ["--run", str(run), "--root", str(dataset.root), "--samples", "8", "--output", str(out)]
    )
    (row,) = json.loads(out.read_text())["checkpoints"]
    assert row["action_change_shuffled"] > 1e-4 and row["l1_shuffled_history"] != row["l1_encoder_z"]


@pytest.mark.slow
def test_latent_usage_measures_only_the_checkpoints_its_output_lacks(tmp_path: Path) -> None:
    dataset = make_dataset(tmp_path / "dataset")
    run = tmp_path / "run"
    _checkpoint(run, dataset, 2.0)
    out = tmp_path / "usage.json"
    argv = ["--run", str(run), "--root", str(dataset.root), "--samples", "8", "--output", str(out)]
    latent_usage.main(argv)
    first = json.loads(out.read_text())["checkpoints"]
    first[0]["kl_total"] = -1.0  # a marker: a checkpoint measured again would lose it
    out.write_text(json.dumps({**json.loads(out.read_text()), "checkpoints": first}))
    shutil.copytree(run / "checkpoints" / "000001", run / "checkpoints" / "000002")  # training went on
    latent_usage.main(argv)
    rows = json.loads(out.read_text())["checkpoints"]
    assert [r["step"] for r in rows] == [1, 2] and rows[0]["kl_total"] == -1.0
    assert rows[1]["kl_total"] == pytest.approx(2.0 * TINY["latent_dim"], abs=1e-2)
    with pytest.raises(SystemExit):  # other samples: another measurement, refused in one line
        latent_usage.main([*argv[:-4], "--samples", "4", "--output", str(out)])


def _eval_info(path: Path, outcomes: list[str], first_seed: int = 200_000) -> None:
    episodes = [{"seed": first_seed + i, "outcome": o} for i, o in enumerate(outcomes)]
    path.mkdir(parents=True, exist_ok=True)
    (path / "eval_info.json").write_text(json.dumps({"ghcbc_outcomes": {"episodes": episodes}}))


def test_paired_test_counts_discordant_episodes_and_commits_its_records(tmp_path: Path) -> None:
    run = tmp_path / "run"
    _eval_info(run / "test_mean" / "007500", ["success", "success", "success", "no_grasp", "timeout"])
    _eval_info(run / "test_prior" / "007500", ["success", "no_grasp", "no_grasp", "no_grasp", "success"])
    results, out = tmp_path / "results", tmp_path / "results" / "paired.json"
    paired_test.main([
        "--a", f"z_mean={run / 'test_mean' / '007500'}", "--b", f"z_zero={run / 'test_prior' / '007500'}",
        "--copy-to", str(results), "--output", str(out),
    ])  # fmt: skip
    report = json.loads(out.read_text())
    assert (report["a"]["pc_success"], report["b"]["pc_success"], report["n_episodes"]) == (60.0, 40.0, 5)
    assert report["seeds"] == "200000..200004"
    assert report["discordant"] == {"z_mean_only": 2, "z_zero_only": 1}
    assert report["p_value"] == 1.0  # 2 against 1 is no evidence
    copied = results / "test_mean" / "basketball" / "ghcbc" / "007500.json"
    assert json.loads(copied.read_text())["ghcbc_outcomes"]["episodes"][0]["seed"] == 200_000
    with pytest.raises(SystemExit, match="expected LABEL=PATH"):
        paired_test.main(["--a", str(run), "--b", "x=y", "--output", str(out)])
    with pytest.raises(SystemExit, match="pass --copy-to"):
        paired_test.main(
            ["--a", f"m={run / 'test_mean' / '007500'}", "--b", f"z={copied}", "--output", str(out)]
        )


def test_paired_test_can_count_other_outcomes_than_success(tmp_path: Path) -> None:
    low, high = tmp_path / "low" / "003000", tmp_path / "high" / "003000"
    _eval_info(low, ["timeout", "success", "dropped", "no_grasp"], first_seed=100_000)
    _eval_info(high, ["no_grasp", "success", "no_grasp", "grasped_distractor"], first_seed=100_000)
    out = tmp_path / "paired.json"
    lifted = "success,wrong_box,timeout,missed_box,dropped"
    paired_test.main([
        "--a", f"low={low}", "--b", f"high={high}", "--task", "sort", "--count", lifted,
        "--copy-to", str(tmp_path / "results"), "--output", str(out),
    ])  # fmt: skip
    report = json.loads(out.read_text())
    # Success alone would be 25 % each and no discordant pair; the lift separates them.
    assert (report["a"]["pc_counted"], report["b"]["pc_counted"]) == (75.0, 25.0)
    assert report["discordant"] == {"low_only": 2, "high_only": 0}
    assert report["counted"] == sorted(lifted.split(","))
    with pytest.raises(SystemExit, match="--count 'succes'"):
        paired_test.main(["--a", f"l={low}", "--b", f"h={high}", "--task", "sort", "--count", "succes",
                          "--output", str(out)])  # fmt: skip


def test_history_window_holds_the_past_actions_of_the_segment_only():
    from experiments.diagnostics.history_information import history_window

    actions = np.arange(1, 7, dtype=np.float32)[:, None]  # a_t = t + 1, one action dimension
    steps_since_toggle = np.array([0, 1, 2, 0, 1, 2], dtype=np.float32)  # a toggle at t = 2
    window = history_window(actions, steps_since_toggle, k=2)
    # slots (t-2, t-1) and the count of valid ones; nothing from before the toggle or the episode
    expected = [[0, 0, 0], [0, 1, 1], [1, 2, 2], [0, 0, 0], [0, 4, 1], [4, 5, 2]]
    np.testing.assert_array_equal(window, expected)


def test_chunks_repeat_the_last_action_and_mark_it_as_padding():
    from experiments.diagnostics.history_information import chunks

    target, real = chunks(np.arange(3, dtype=np.float32)[:, None], horizon=2)
    np.testing.assert_array_equal(target[..., 0], [[0, 1], [1, 2], [2, 2]])
    np.testing.assert_array_equal(real, [[True, True], [True, True], [True, False]])


@pytest.mark.slow
def test_fit_and_score_finds_the_input_that_carries_the_target():
    from experiments.diagnostics.history_information import fit_and_score

    rng = np.random.default_rng(0)
    x = rng.normal(size=(600, 2)).astype(np.float32)
    y = np.repeat(np.sin(2 * x[:, :1])[:, :, None], 2, axis=1)  # (N, H=2, A=1), a function of x[:, 0]
    mask = np.ones((600, 2), dtype=np.float32)
    with_it, _ = fit_and_score(x[:400], y[:400], mask[:400], x[400:], y[400:], mask[400:], 400, 0)
    without, _ = fit_and_score(x[:400, 1:], y[:400], mask[:400], x[400:, 1:], y[400:], mask[400:], 400, 0)
    assert with_it.mean() < 0.5 * without.mean()


def test_each_input_set_adds_only_what_it_names():
    from experiments.diagnostics.history_information import INPUT_SETS, inputs

    from lerobot_ghcbc.constants import REFERENCE_EE_POSE, REFERENCE_STATE, STEPS_SINCE_TOGGLE

    t, objects, scene = 6, 5, 4
    demo = {
        "actions": np.ones((t, 8)),
        "ee_pose": np.zeros((t, 8)),
        "state": np.zeros((t, 8)),
        REFERENCE_STATE: np.zeros((t, 8)),
        REFERENCE_EE_POSE: np.zeros((t, 8)),
        STEPS_SINCE_TOGGLE: np.arange(t, dtype=np.float32),
        "objects": np.zeros((t, objects)),
        "scene_0": np.zeros((t, scene)),
    }
    width = {which: inputs(demo, which).shape[1] for which in INPUT_SETS}
    current = 4 * 8 + objects
    assert width == {
        "current": current,
        "current+history": current + 20 * 8 + 1,
        "current+last_action": current + 8 + 1,
        "current+history_length": current + 1,
        "current+clock": current + 1 + scene,
        "no_objects": current - objects,
    }
    np.testing.assert_array_equal(inputs(demo, "current+history_length")[:, -1], np.minimum(np.arange(t), 20))


@pytest.mark.slow
def test_condition_frames_sees_the_dimmer_scene_darker_and_the_checker_higher_in_contrast(
    tmp_path: Path,
) -> None:
    out = tmp_path / "frames.json"
    condition_frames.main(["--task", "basketball", "--episodes", "1", "--output", str(out)])
    rows = json.loads(out.read_text())["conditions"]
    assert "unseen_colours" not in rows  # basketball has no random colours to change
    assert rows["default"]["brightness_ratio"]["mean"] == 1.0
    assert rows["dimmer"]["brightness_ratio"]["mean"] < 0.8
    assert rows["brighter"]["brightness_ratio"]["mean"] > 1.05
    assert rows["table_contrast"]["contrast_ratio"]["mean"] > 1.5


def _summary(path: Path, policy: str, seeds: dict[int, list[str] | None]) -> Path:
    """A collect-written summary of `policy` on basketball: a per_seed record per training seed,
    tested (its outcomes on test seeds 200000..) or not (None)."""
    records = []
    for seed, outcomes in seeds.items():
        test = None
        if outcomes is not None:
            n, pc = len(outcomes), 100 * outcomes.count("success") / len(outcomes)
            _eval_info(path.parent / f"test_{seed}", outcomes)
            info = path.parent / f"test_{seed}" / "eval_info.json"
            info.write_text(
                json.dumps({**json.loads(info.read_text()), "overall": {"pc_success": pc, "n_episodes": n}})
            )
            test = {
                "pc_success": pc,
                "n_episodes": n,
                "eval_info": str(path.parent / f"test_{seed}" / "eval_info.json"),
            }
        records.append({"seed": seed, "selected_step": 1200, "test": test})
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(
        json.dumps({"basketball": {policy: {"command": f"lerobot-train {policy}", "per_seed": records}}})
    )
    return path


def test_best_recipes_pairs_the_seeds_both_sides_tested(tmp_path: Path) -> None:
    from experiments.diagnostics import best_recipes

    s, f = "success", "no_grasp"
    a = _summary(
        tmp_path / "a" / "summary.json", "ghcbc", {1000: [s, s, f, f], 1001: [s, s, s, f], 1002: None}
    )
    b = _summary(
        tmp_path / "b" / "summary.json", "row1", {1000: [s, s, s, s], 1001: [s, f, f, f], 1003: [s, s, s, s]}
    )
    out = tmp_path / "cmp.json"
    best_recipes.main(["--task", "basketball", "--a", f"ghcbc={a}", "--b", f"row1={b}", "--output", str(out)])
    report = json.loads(out.read_text())
    assert report["tested_seeds"] == [[1000, 1001], [1000, 1001, 1003]]
    assert [r["seed"] for r in report["per_seed"]] == [1000, 1001]  # 1002 untested, 1003 one-sided
    assert [r["discordant"] for r in report["per_seed"]] == [[0, 2], [2, 0]]
    assert report["pooled"]["pc_success"] == [62.5, 62.5] and report["pooled"]["discordant"] == [2, 2]
    assert report["per_seed_difference"]["per_seed"] == [-50.0, 50.0]
    assert report["per_seed_difference"]["same_sign"] is False
    assert report["recipes"][1] == {"command": "lerobot-train row1"}
    assert "label" not in report  # the README's table then names the recipe by the file's name
    best_recipes.main(
        [
            "--task",
            "basketball",
            "--a",
            f"ghcbc={a}",
            "--b",
            f"row1={b}",
            "--output",
            str(out),
            "--label",
            "two stages",
        ]
    )
    assert json.loads(out.read_text())["label"] == "two stages"
    with pytest.raises(SystemExit, match="expected POLICY=SUMMARY"):
        best_recipes.main(["--task", "basketball", "--a", str(a), "--b", f"row1={b}", "--output", str(out)])
    with pytest.raises(SystemExit, match="no per_seed records of act"):
        best_recipes.main(
            ["--task", "basketball", "--a", f"act={a}", "--b", f"row1={b}", "--output", str(out)]
        )
    lone = _summary(tmp_path / "c" / "summary.json", "row1", {1005: [s]})
    before = out.read_text()
    with pytest.raises(SystemExit, match="no training seed is tested on both sides"):
        best_recipes.main(
            ["--task", "basketball", "--a", f"ghcbc={a}", "--b", f"row1={lone}", "--output", str(out)]
        )
    assert out.read_text() == before  # a refused comparison leaves the earlier file as it was

"""The recorder: what it writes, that it reloads offline, and that it never leaves a partial dataset."""

import hashlib
import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import torch
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from lerobot_ghcbc.constants import (
    ACTION,
    OBS_EE_POSE,
    OBS_STATE,
    OBS_WRIST_IMAGE,
    REFERENCE_EE_POSE,
    REFERENCE_STATE,
    STEPS_SINCE_TOGGLE,
    TASKS,
)
from lerobot_ghcbc.datasets import record as record_module
from lerobot_ghcbc.datasets.record import RECORDING_INFO, RecordConfig, make_env, record, run_expert_episode
from lerobot_ghcbc.experts import make_expert

NUM_EPISODES = 2  # episodes per dataset recorded by conftest.record_dataset
# AV1 at CRF 30 on 160 x 120 renders: the measured mean absolute error is ~1-2 grey levels; 4 leaves
# margin for codec builds, while a wrong frame (another step, another seed) differs by ~10-40.
VIDEO_MEAN_ABS_TOLERANCE = 4.0


def episode_arrays(dataset: LeRobotDataset, episode: int) -> dict[str, np.ndarray]:
    """All frames of one episode as numpy; images back to (T, H, W, 3) uint8."""
    start = dataset.meta.episodes["dataset_from_index"][episode]
    end = dataset.meta.episodes["dataset_to_index"][episode]
    items = [dataset[i] for i in range(start, end)]
    out = {
        k: torch.stack([it[k] for it in items]).numpy()
        for k in items[0]
        if isinstance(items[0][k], torch.Tensor)
    }
    out[OBS_WRIST_IMAGE] = np.round(out[OBS_WRIST_IMAGE].transpose(0, 2, 3, 1) * 255).astype(np.uint8)
    out["task"] = [it["task"] for it in items]
    return out


def seeds_of(root: Path) -> list[int]:
    return json.loads((root / RECORDING_INFO).read_text())["seeds"]


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_reload_offline_with_declared_features(record_dataset, task):
    root, repo_id = record_dataset(task)
    ds = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    assert ds.num_episodes == NUM_EPISODES
    expected = {
        OBS_WRIST_IMAGE: (3, 120, 160),
        OBS_STATE: (8,),
        OBS_EE_POSE: (8,),
        ACTION: (8,),
        REFERENCE_STATE: (8,),
        REFERENCE_EE_POSE: (8,),
        STEPS_SINCE_TOGGLE: (),
    }
    item = ds[0]
    for key, shape in expected.items():
        assert item[key].dtype == torch.float32, key
        assert tuple(item[key].shape) == shape, key
    assert isinstance(item["task"], str) and item["task"]
    assert ds.fps == 20


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_stored_frames_are_the_rendered_successful_rollouts(record_dataset, task):
    root, repo_id = record_dataset(task)
    ds = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    env, expert = make_env(task), make_expert(task)
    for ep, seed in enumerate(seeds_of(root)):
        rollout = run_expert_episode(env, expert, seed)
        assert rollout.success  # only successes are kept, and they replay to success
        stored = episode_arrays(ds, ep)
        np.testing.assert_array_equal(stored[OBS_WRIST_IMAGE], np.stack(rollout.wrist))  # PNG: exact
        np.testing.assert_array_equal(stored[OBS_STATE], np.stack(rollout.state))
        np.testing.assert_array_equal(stored[OBS_EE_POSE], np.stack(rollout.ee_pose))
        np.testing.assert_array_equal(stored[ACTION], np.stack(rollout.ee_action))
        assert set(stored["task"]) == {rollout.task}
    env.close()


@pytest.mark.slow
def test_video_frames_match_png_within_codec_tolerance(record_dataset):
    png = LeRobotDataset(*reversed(record_dataset("push_button")), video_backend="pyav")
    root, repo_id = record_dataset("push_button", images="video")
    video = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    assert video.meta.video_keys == [OBS_WRIST_IMAGE]
    for ep in range(NUM_EPISODES):
        a, b = episode_arrays(png, ep), episode_arrays(video, ep)
        err = np.abs(a[OBS_WRIST_IMAGE].astype(float) - b[OBS_WRIST_IMAGE]).mean(axis=(1, 2, 3))
        assert err.max() < VIDEO_MEAN_ABS_TOLERANCE
        # frame t decodes closest to render t, not to its neighbours (no off-by-one in time)
        shifted = np.abs(a[OBS_WRIST_IMAGE][1:].astype(float) - b[OBS_WRIST_IMAGE][:-1]).mean()
        assert err.mean() < shifted
        np.testing.assert_array_equal(a[OBS_STATE], b[OBS_STATE])


def _tree_hashes(root: Path, pattern: str) -> dict[str, str]:
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.glob(pattern))
        if p.is_file()
    }


def _tables(root: Path, pattern: str) -> dict[str, pa.Table]:
    # Schema metadata is left out: HF `datasets` stamps a random "fingerprint" into every parquet file.
    return {
        str(p.relative_to(root)): pq.read_table(p).replace_schema_metadata(None)
        for p in sorted(root.glob(pattern))
    }


@pytest.mark.slow
def test_same_seeds_give_byte_identical_data(record_dataset, tmp_path):
    root, _ = record_dataset("push_button")
    again = tmp_path / "again"
    record(
        RecordConfig(task="push_button", root=again, num_episodes=NUM_EPISODES, images="png", progress=False)
    )
    for pattern in ("data/**/*.parquet", "meta/**/*.parquet"):
        first, second = _tables(root, pattern), _tables(again, pattern)
        assert first and first.keys() == second.keys()
        for name in first:  # every column, PNG bytes included, is identical
            assert first[name].equals(second[name]), name
    for name in ("meta/info.json", "meta/stats.json", RECORDING_INFO):
        assert (root / name).read_bytes() == (again / name).read_bytes(), name


@pytest.mark.slow
def test_history_delta_timestamps_pad_masks(record_dataset):
    root, repo_id = record_dataset("push_button")
    dt = 1 / 20
    ds = LeRobotDataset(
        repo_id,
        root=root,
        video_backend="pyav",
        delta_timestamps={OBS_STATE: [-2 * dt, -dt, 0.0], ACTION: [0.0, dt, 2 * dt]},
    )
    start = ds.meta.episodes["dataset_from_index"][1]
    end = ds.meta.episodes["dataset_to_index"][1]
    first, second, last = ds[start], ds[start + 1], ds[end - 1]
    assert first[f"{OBS_STATE}_is_pad"].tolist() == [True, True, False]
    assert second[f"{OBS_STATE}_is_pad"].tolist() == [True, False, False]
    assert last[f"{ACTION}_is_pad"].tolist() == [False, True, True]
    # padding repeats the edge frame of the same episode, never a frame of episode 0
    torch.testing.assert_close(first[OBS_STATE][0], first[OBS_STATE][2])
    torch.testing.assert_close(second[OBS_STATE][1], first[OBS_STATE][2])


@pytest.mark.slow
def test_joint_and_ee_datasets_share_trajectories_and_joint_replay_succeeds(record_dataset):
    ee_root, ee_repo = record_dataset("push_button", "ee_pose")
    j_root, j_repo = record_dataset("push_button", "joint")
    assert seeds_of(ee_root) == seeds_of(j_root)
    ee = LeRobotDataset(ee_repo, root=ee_root, video_backend="pyav")
    joint = LeRobotDataset(j_repo, root=j_root, video_backend="pyav")
    assert joint.meta.features[ACTION]["names"][0] == "right_j0"
    env = make_env("push_button", action_space="joint")
    for ep, seed in enumerate(seeds_of(j_root)):
        a, b = episode_arrays(ee, ep), episode_arrays(joint, ep)
        for key in (OBS_WRIST_IMAGE, OBS_STATE, OBS_EE_POSE, REFERENCE_STATE, STEPS_SINCE_TOGGLE):
            np.testing.assert_array_equal(a[key], b[key])
        np.testing.assert_array_equal(a[ACTION][:, 7], b[ACTION][:, 7])  # same gripper command
        obs, _ = env.reset(seed=seed)
        for t, action in enumerate(b[ACTION]):
            np.testing.assert_array_equal(obs["agent_pos"], b[OBS_STATE][t])
            obs, _, terminated, _, info = env.step(action)
        assert terminated and info["is_success"]
    env.close()


@pytest.mark.slow
def test_overwrite_replaces_only_a_dataset(tmp_path, capsys):
    root = tmp_path / "ds"
    root.mkdir()
    (root / "keep.txt").write_text("old")
    argv = [
        "--task",
        "push_button",
        "--num-episodes",
        "1",
        "--root",
        str(root),
        "--no-progress",
        "--images",
        "png",
    ]
    assert record_module.main(argv) == 2
    err = capsys.readouterr().err
    assert "already exists" in err and "--overwrite" in err
    assert record_module.main([*argv, "--overwrite"]) == 2  # unrelated files: never deleted
    assert "is not a LeRobotDataset" in capsys.readouterr().err
    assert (root / "keep.txt").read_text() == "old"

    (root / "keep.txt").unlink()  # an empty directory may be replaced
    assert record_module.main([*argv, "--overwrite"]) == 0
    before = _tree_hashes(root, "**/*")
    assert record_module.main([*argv, "--overwrite", "--seed", "1"]) == 0  # a dataset is replaced
    assert _tree_hashes(root, "**/*") != before
    assert LeRobotDataset("local/x", root=root).num_episodes == 1

    (root / "data" / "notes.txt").write_text("mine")  # a dataset holding a foreign file is refused
    assert record_module.main([*argv, "--overwrite"]) == 2
    assert "data/notes.txt" in capsys.readouterr().err
    assert (root / "data" / "notes.txt").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["ds"]  # no staging dir left behind


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--task", "juggle"], "sort, push_button, basketball"),
        (["--task", "sort", "--num-episodes", "0"], "--num-episodes must be positive"),
        (["--task", "sort", "--action-space", "cartesian"], "ee_pose, joint"),
        (["--task", "sort", "--images", "jpeg"], "video, png"),
        (["--task", "sort", "--episode-length", "0"], "--episode-length must be >= 1"),
        (
            ["--task", "sort", "--carry-height", "0.9"],
            "--carry-height 0.9: carry_height=0.9 m is outside [0.1, 0.6]",
        ),
        (["--task", "push_button", "--carry-height", "0.4"], "the push_button expert has no option"),
    ],
)
def test_bad_arguments_give_clear_errors(tmp_path, capsys, argv, message):
    assert record_module.main([*argv, "--root", str(tmp_path / "ds")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "ds").exists()


@pytest.mark.slow
@pytest.mark.parametrize("overwrite", [False, True])
def test_interrupted_record_leaves_no_partial_dataset(tmp_path, monkeypatch, overwrite):
    root = tmp_path / "ds"
    if overwrite:
        record(RecordConfig(task="push_button", root=root, num_episodes=1, images="png", progress=False))
        before = _tree_hashes(root, "**/*")
    calls = {"n": 0}
    real = record_module.run_expert_episode

    def interrupt_on_third(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:  # two episodes are already saved when Ctrl-C arrives
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(record_module, "run_expert_episode", interrupt_on_third)
    with pytest.raises(KeyboardInterrupt):
        record(
            RecordConfig(
                task="push_button",
                root=root,
                num_episodes=5,
                images="png",
                progress=False,
                overwrite=overwrite,
            )
        )
    assert calls["n"] == 3
    if overwrite:
        assert _tree_hashes(root, "**/*") == before  # the old dataset is untouched
    else:
        assert not root.exists()
    assert [p.name for p in tmp_path.iterdir()] == (["ds"] if overwrite else [])


@pytest.mark.slow
def test_carry_height_and_episode_length_shape_the_demos_and_their_provenance(tmp_path):
    """A higher sort carry is what the demos do, and the recording says so (and its step limit)."""
    for carry, expected in ((None, 0.2), (0.4, 0.4)):
        root = tmp_path / f"carry_{carry}"
        record(
            RecordConfig(
                task="sort",
                root=root,
                num_episodes=1,
                images="png",
                progress=False,
                carry_height=carry,
                episode_length=240,
            )
        )
        info = json.loads((root / RECORDING_INFO).read_text())
        assert info["episode_length"] == 240
        assert info["expert_options"] == {"carry_height": expected}
        table = pq.read_table(next((root / "data").rglob("*.parquet")))
        z = np.stack(table[OBS_EE_POSE].to_numpy(zero_copy_only=False))[:, 2]
        closed = np.stack(table[ACTION].to_numpy(zero_copy_only=False))[:, -1] > 0.5
        assert abs(z[closed].max() - expected) < 0.02  # the pinch point's height while holding the block


@pytest.mark.slow
def test_recording_videos_prints_no_ffmpeg_chatter(tmp_path, capfd):
    # FFmpeg writes straight to file descriptor 2, past Python's logging: capfd sees what a user sees.
    record(RecordConfig(task="push_button", root=tmp_path / "demos", num_episodes=3, progress=False))
    err = capfd.readouterr().err
    assert "moov atom" not in err and "[mp4 @" not in err, err[-2000:]

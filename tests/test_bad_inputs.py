"""What a bad input gets, table-driven: every CLI of the project (record, annotate, view, presets)
and LeRobot's own `lerobot-train` / `lerobot-eval` with our policy and env configs.

Each case must exit non-zero, print a last line that names the argument and the expected value
(no traceback), and change no file of the workspace it runs in, except under `out/` (the run's own
output). The workspace is the working directory and holds every input the cases name: two tiny
datasets, a checkpoint config, a directory of unrelated files, a plain file. Most cases call the
entry points in-process (parsing fails before any work); a few run the installed console scripts.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

os.environ["HF_HUB_OFFLINE"] = "1"

from lerobot.configs.types import FeatureType, PolicyFeature
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from lerobot_ghcbc import presets
from lerobot_ghcbc.constants import (
    ACTION,
    ANNOTATION_KEYS,
    LEGACY_ANNOTATION_KEYS,
    OBS_EE_POSE,
    OBS_STATE,
    OBS_WRIST_IMAGE,
)
from lerobot_ghcbc.datasets import annotate, record, view
from lerobot_ghcbc.envs import contact_sheet
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.segments import segment_annotations

BIN = Path(sys.executable).parent
PLAIN = "data/plain"  # GHCBC-ready: wrist camera, state, EE pose, action, annotations
BARE = "data/bare"  # another robot's layout: `observation.image`, 4-D state, no EE pose, no annotations
LEGACY = "data/legacy"  # PLAIN as an earlier release annotated it: keys `ghcbc.*`, not `observation.ghcbc.*`
CKPT = "ckpt"  # a GHCBC config.json, as in a checkpoint's pretrained_model/
NOTES = "notes"  # unrelated files that no --overwrite may delete
FILE = "file.txt"
VIDEO = "data/video"  # PLAIN with its camera as an AV1 video, as the recorder writes it
NO_TOGGLE = "data/no_toggle"  # BARE with an 8-D action whose gripper channel 7 never closes
DATA_FILE = "data/chunk-000/file-000.parquet"  # every tiny dataset holds one of each
EPISODES_FILE = "meta/episodes/chunk-000/file-000.parquet"
VIDEO_FILE = f"videos/{OBS_WRIST_IMAGE}/chunk-000/file-000.mp4"
RESTORE = "restore it from where the dataset came from"
TINY = ["--policy.vision_backbone=small_cnn", "--policy.dim_model=32", "--policy.n_heads=2"]
TRAIN = ["--policy.type=ghcbc", "--dataset.repo_id=local/plain", f"--dataset.root={PLAIN}",
         "--policy.device=cpu", "--policy.push_to_hub=false", "--wandb.enable=false", "--steps=1",
         "--num_workers=0", "--batch_size=2", "--output_dir=out/train"]  # fmt: skip
EVAL = [f"--policy.path={CKPT}", "--policy.device=cpu", "--env.type=ghcbc_sawyer", "--output_dir=out/eval"]


@dataclass(frozen=True)
class Bad:
    cli: str  # "record" | "annotate" | "view" | "presets" | "contact_sheet" | "lerobot-train" | "lerobot-eval"
    argv: tuple[str, ...]
    expect: tuple[str, ...]  # substrings of the last line: the argument, the value expected
    installed: bool = False  # run the installed console script in a subprocess


def bad(cli: str, argv: list[str], *expect: str, installed: bool = False) -> Bad:
    return Bad(cli, tuple(argv), expect, installed)


CASES = {
    # -- recorder ------------------------------------------------------------------------------
    "record-task": bad("record", ["--task", "juggle", "--root", "out/r"], "--task 'juggle'", "sort, push_button"),
    "record-episodes": bad(
        "record", ["--task", "sort", "--num-episodes", "0", "--root", "out/r"], "--num-episodes", ">= 1"
    ),
    "record-space": bad(
        "record", ["--task", "sort", "--action-space", "xyz", "--root", "out/r"], "--action-space", "ee_pose, joint"
    ),
    "record-images": bad("record", ["--task", "sort", "--images", "jpeg", "--root", "out/r"], "--images", "video, png"),
    "record-seed": bad("record", ["--task", "sort", "--seed", "-1", "--root", "out/r"], "--seed", ">= 0"),
    "record-vcodec": bad("record", ["--task", "sort", "--vcodec", "nope", "--root", "out/r"], "--vcodec", "libsvtav1"),
    "record-int": bad("record", ["--task", "sort", "--num-episodes", "x", "--root", "out/r"], "--num-episodes", "int"),
    "record-required": bad("record", ["--root", "out/r"], "required", "--task"),
    "record-exists": bad("record", ["--task", "sort", "--root", NOTES], "--root", "already exists", "--overwrite"),
    "record-overwrite-notes": bad(
        "record", ["--task", "sort", "--root", NOTES, "--overwrite"], "--overwrite refused", "--root", "expected a"
    ),
    "record-overwrite-parent": bad(
        "record", ["--task", "sort", "--root", "data", "--overwrite"], "not a LeRobotDataset", "expected a dataset"
    ),
    "record-overwrite-extra": bad(
        "record", ["--task", "sort", "--root", BARE, "--overwrite"], "also holds", "notes.txt", "expected only"
    ),
    "record-overwrite-file": bad(
        "record", ["--task", "sort", "--root", FILE, "--overwrite"], "--root", "expected a LeRobotDataset directory"
    ),
    # -- annotate ------------------------------------------------------------------------------
    "annotate-not-dataset": bad("annotate", ["--root", NOTES], "--root", "not a LeRobotDataset", "expected a dataset"),
    "annotate-state-key": bad("annotate", ["--root", BARE, "--state-key", "nope"], "--state-key 'nope'", "expected one of"),
    "annotate-action-key": bad("annotate", ["--root", BARE, "--action-key", "nope"], "--action-key 'nope'", "expected one"),
    "annotate-ee-pose-key": bad(
        "annotate", ["--root", BARE, "--ee-pose-key", OBS_EE_POSE], "--ee-pose-key", "'none'", "--policy.pose_input=joint"
    ),
    "annotate-gripper-range": bad("annotate", ["--root", BARE, "--gripper-index", "9"], "--gripper-index 9", "0 <= N < 4"),
    "annotate-gripper-int": bad("annotate", ["--root", BARE, "--gripper-index", "x"], "--gripper-index 'x'", "integer"),
    "annotate-gripper-auto": bad("annotate", ["--root", BARE], "--gripper-index", "0 <= N < 4"),
    "annotate-nested": bad(
        "annotate", ["--root", PLAIN, "--output-root", f"{PLAIN}/sub"], "--output-root", "overlaps", "separate"
    ),
    "annotate-overwrite-notes": bad(
        "annotate", ["--root", BARE, "--output-root", NOTES, "--overwrite"], "--output-root", "--overwrite refused"
    ),
    "annotate-done": bad("annotate", ["--root", PLAIN, "--output-root", "out/a"], "already holds", "expected a dataset"),
    "annotate-convert-notes": bad(
        "annotate", ["--root", LEGACY, "--output-root", NOTES, "--overwrite"], "--output-root", "--overwrite refused"
    ),
    # -- view ----------------------------------------------------------------------------------
    "view-episode": bad("view", ["--root", PLAIN, "--episode", "5", "--output-dir", "out/v"], "--episode 5", "0 <= N < 2"),
    "view-not-dataset": bad("view", ["--root", NOTES, "--output-dir", "out/v"], "--root", "expected a dataset"),
    "view-image-key": bad(
        "view", ["--root", PLAIN, "--image-key", "top", "--output-dir", "out/v"], "--image-key 'top'", "expected one of"
    ),
    "view-ee-pose-key": bad("view", ["--root", BARE, "--output-dir", "out/v"], "--ee-pose-key", "expected one of"),
    "view-num-frames": bad("view", ["--root", PLAIN, "--num-frames", "2", "--output-dir", "out/v"], "--num-frames", ">= 3"),
    "view-output-file": bad("view", ["--root", PLAIN, "--output-dir", FILE], "--output-dir", "expected a directory"),
    # -- presets -------------------------------------------------------------------------------
    "contact-sheet-exists": bad("contact_sheet", ["--out", FILE], "--out", "already exists", "--overwrite"),
    "contact-sheet-suffix": bad("contact_sheet", ["--out", "out/sheet.jpg"], "--out", "expected a .png"),
    "contact-sheet-seed": bad("contact_sheet", ["--out", "out/s.png", "--seeds", "-1"], "--seeds", ">= 0"),
    "presets-unknown": bad("presets", ["gpu"], "argument preset", "'gpu'", "cpu"),
    "presets-missing": bad("presets", [], "required", "preset"),
    "presets-extra": bad("presets", ["cpu", "tiny"], "unrecognized arguments", "tiny"),
    # -- lerobot-train: GHCBCConfig.__post_init__ through draccus ------------------------------
    "train-chunk": bad("lerobot-train", [*TRAIN, "--policy.chunk_size=0"], "--policy.chunk_size=0", ">= 1"),
    "train-pose-input": bad(
        "lerobot-train", [*TRAIN, "--policy.pose_input=gcbc+ee"], "--policy.pose_input='gcbc+ee'", "'gcbc'"
    ),
    "train-latent": bad("lerobot-train", [*TRAIN, "--policy.latent=vae"], "--policy.latent='vae'", "'cvae'"),
    "train-history": bad("lerobot-train", [*TRAIN, "--policy.history_length=0"], "--policy.history_length=0", ">= 1"),
    "train-ensemble": bad(
        "lerobot-train", [*TRAIN, "--policy.n_action_steps=5"], "--policy.n_action_steps=5", "--policy.n_action_steps=1"
    ),
    "train-heads": bad(
        "lerobot-train", [*TRAIN, "--policy.dim_model=30", "--policy.n_heads=4"], "--policy.dim_model=30", "divisible"
    ),
    "train-backbone": bad(
        "lerobot-train", [*TRAIN, "--policy.vision_backbone=vgg16"], "--policy.vision_backbone='vgg16'", "resnet18"
    ),
    "train-thresholds": bad(
        "lerobot-train", [*TRAIN, "--policy.gripper_open_threshold=0.7"], "--policy.gripper_open_threshold=0.7", "0.4"
    ),
    "train-legacy-dataset": bad(
        "lerobot-train", [*TRAIN[:2], f"--dataset.root={LEGACY}", *TRAIN[3:], *TINY], "earlier names",
        f"lerobot-ghcbc-annotate --root {LEGACY} --output-root {LEGACY}_ghcbc", f"--dataset.root={LEGACY}_ghcbc",
    ),
    "train-env-task": bad(
        "lerobot-train", [*TRAIN, "--env.type=ghcbc_sawyer", "--env.task=bogus"], "--env.task 'bogus'", "sort"
    ),
    # -- lerobot-eval: SawyerEnvConfig and the checkpoint's GHCBCConfig through draccus --------
    "eval-task": bad("lerobot-eval", [*EVAL, "--env.task=bogus"], "--env.task 'bogus'", "push_button"),
    "eval-space": bad("lerobot-eval", [*EVAL, "--env.action_space=xyz"], "--env.action_space 'xyz'", "ee_pose"),
    "eval-lighting": bad("lerobot-eval", [*EVAL, "--env.lighting=disco"], "--env.lighting 'disco'", "shadows"),
    "eval-fps": bad("lerobot-eval", [*EVAL, "--env.fps=30"], "--env.fps", "20"),
    "eval-length": bad("lerobot-eval", [*EVAL, "--env.episode_length=0"], "--env.episode_length=0", ">= 1"),
    "eval-chunk": bad("lerobot-eval", [*EVAL, "--policy.chunk_size=0"], "--policy.chunk_size=0", ">= 1"),
    # -- the installed console scripts, end to end ---------------------------------------------
    "installed-train-parse": bad(
        "lerobot-train", [*TRAIN, "--policy.pose_input=gcbc+ee"], "--policy.pose_input", "'joint'", installed=True
    ),
    "installed-train-image-key": bad(
        "lerobot-train", [*TRAIN, *TINY, "--policy.image_key=top"], "--policy.image_key='top'", "set --policy.image_key",
        installed=True,
    ),
    "installed-train-legacy-dataset": bad(
        "lerobot-train", [*TRAIN[:2], f"--dataset.root={LEGACY}", *TRAIN[3:], *TINY],
        f"lerobot-ghcbc-annotate --root {LEGACY} --output-root {LEGACY}_ghcbc", installed=True,
    ),
    "installed-train-gripper": bad(
        "lerobot-train", [*TRAIN, *TINY, "--policy.gripper_index=12"], "--policy.gripper_index=12", "gripper channel",
        installed=True,
    ),
    "installed-eval-env": bad("lerobot-eval", [*EVAL, "--env.task=bogus"], "--env.task 'bogus'", "sort", installed=True),
    "installed-record": bad("record", ["--task", "juggle", "--root", "out/r"], "--task", "basketball", installed=True),
    "installed-presets": bad("presets", ["gpu"], "argument preset", "choose from", installed=True),
}  # fmt: skip


# -- bad data: broken copies of PLAIN / VIDEO, each checked by every command that reads it -----


def _cut(path: Path, keep: float | int) -> None:
    """Cut a file short: keep a fraction of it (float) or all but `keep` bytes (int, negative)."""
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * keep)] if isinstance(keep, float) else data[:keep])


def _edit_info(root: Path, **changes) -> None:
    info = json.loads((root / "meta/info.json").read_text())
    for key, value in changes.items():
        if key.startswith("shape_of_"):
            info["features"][value[0]]["shape"] = value[1]
        elif key == "extra_feature":
            info["features"][value] = {"dtype": "float32", "shape": [3], "names": None}
        else:
            info[key] = value
    (root / "meta/info.json").write_text(json.dumps(info, indent=4))


def _set_value(key: str, episode: int, frame: int, value: float) -> Callable[[Path], None]:
    """Write `value` into every channel of `key` at one frame of the data file."""

    def edit(root: Path) -> None:
        table = pq.read_table(root / DATA_FILE)
        column = table.column(key).combine_chunks()
        values = column.flatten().to_numpy().reshape(len(column), -1).copy()
        row = np.flatnonzero((table.column("episode_index").to_numpy() == episode)
                             & (table.column("frame_index").to_numpy() == frame))[0]  # fmt: skip
        values[row] = value
        array = pa.FixedSizeListArray.from_arrays(pa.array(values.ravel(), pa.float32()), values.shape[1])
        table = table.set_column(table.schema.get_field_index(key), key, array)
        pq.write_table(table, root / DATA_FILE)

    return edit


def _retime(fps: int) -> Callable[[Path], None]:
    """`meta/info.json` and the timestamps say `fps`; the video still plays at the recorded rate."""

    def edit(root: Path) -> None:
        _edit_info(root, fps=fps)
        table = pq.read_table(root / DATA_FILE)
        stamps = pa.array(table.column("frame_index").to_numpy() / fps, pa.float32())
        pq.write_table(table.set_column(table.schema.get_field_index("timestamp"), "timestamp", stamps),
                       root / DATA_FILE)  # fmt: skip
        episodes = pq.read_table(root / EPISODES_FILE)
        for end in ("from_timestamp", "to_timestamp"):
            name = f"videos/{OBS_WRIST_IMAGE}/{end}"
            scaled = pa.array(episodes.column(name).to_numpy() * 10 / fps)
            episodes = episodes.set_column(episodes.schema.get_field_index(name), name, scaled)
        pq.write_table(episodes, root / EPISODES_FILE)

    return edit


def _as_v21(root: Path) -> None:
    """The layout LeRobot v2.1 wrote: one parquet per episode, `meta/episodes.jsonl`, `tasks.jsonl`."""
    info = json.loads((root / "meta/info.json").read_text())
    table = pq.read_table(root / DATA_FILE)
    shutil.rmtree(root / "meta/episodes")
    (root / DATA_FILE).unlink()
    (root / "meta/tasks.parquet").unlink()
    lines = []
    for ep in sorted(set(table.column("episode_index").to_pylist())):
        rows = table.filter(pa.compute.equal(table.column("episode_index"), ep))
        pq.write_table(rows, root / f"data/chunk-000/episode_{ep:06d}.parquet")
        lines.append(json.dumps({"episode_index": ep, "tasks": ["t"], "length": rows.num_rows}))
    (root / "meta/episodes.jsonl").write_text("\n".join(lines) + "\n")
    (root / "meta/tasks.jsonl").write_text(json.dumps({"task_index": 0, "task": "t"}) + "\n")
    info.update(codebase_version="v2.1", total_chunks=1, chunks_size=1000,
                data_path="data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet")  # fmt: skip
    (root / "meta/info.json").write_text(json.dumps(info, indent=4))


# name: (the dataset it is a copy of, what breaks it, what the last line must hold)
BROKEN: dict[str, tuple[str, Callable[[Path], None], tuple[str, ...]]] = {
    "video-cut": (VIDEO, lambda r: _cut(r / VIDEO_FILE, 0.5), (VIDEO_FILE, "cut short", RESTORE)),
    "video-tail": (VIDEO, lambda r: _cut(r / VIDEO_FILE, -40), (VIDEO_FILE, "cut short", RESTORE)),
    "video-empty": (VIDEO, lambda r: _cut(r / VIDEO_FILE, 0.0), (VIDEO_FILE, "not a readable video", RESTORE)),
    "video-missing": (VIDEO, lambda r: (r / VIDEO_FILE).unlink(), (VIDEO_FILE, "is missing", RESTORE)),
    "video-fps": (VIDEO, _retime(20), (VIDEO_FILE, "plays at 10 fps", "fps=20", '"fps": 10')),
    "video-shape": (
        VIDEO, lambda r: _edit_info(r, shape_of_=(OBS_WRIST_IMAGE, [64, 64, 3])),
        (VIDEO_FILE, "32x32 pixels", OBS_WRIST_IMAGE, '"shape": [32, 32, 3]'),
    ),
    "parquet-missing": (PLAIN, lambda r: (r / DATA_FILE).unlink(), (DATA_FILE, "is missing", "episode 0-1", RESTORE)),
    "parquet-cut": (PLAIN, lambda r: _cut(r / DATA_FILE, 0.5), (DATA_FILE, "not a readable parquet file", RESTORE)),
    "parquet-tail": (PLAIN, lambda r: _cut(r / DATA_FILE, -3), (DATA_FILE, "not a readable parquet file", RESTORE)),
    "episodes-cut": (PLAIN, lambda r: _cut(r / EPISODES_FILE, 0.5), (EPISODES_FILE, "not a readable parquet", RESTORE)),
    "info-json": (PLAIN, lambda r: _cut(r / "meta/info.json", 0.5), ("meta/info.json", "not readable JSON", RESTORE)),
    "info-fps": (PLAIN, lambda r: _edit_info(r, fps=30), ("meta/info.json fps=30", DATA_FILE, "(10 fps)", '"fps"')),
    "info-shape": (
        PLAIN, lambda r: _edit_info(r, shape_of_=(OBS_STATE, [9])),
        (f"features['{OBS_STATE}'] has shape [9]", DATA_FILE, '"shape": [8]'),
    ),
    "info-feature": (
        PLAIN, lambda r: _edit_info(r, extra_feature="observation.force"),
        ("'observation.force'", DATA_FILE, "no such column", 'remove it from "features"'),
    ),
    "info-episodes": (
        PLAIN, lambda r: _edit_info(r, total_episodes=3), ("total_episodes=3", "lists 2 episodes", '"total_episodes": 2')
    ),
    "info-frames": (
        PLAIN, lambda r: _edit_info(r, total_frames=15), ("total_frames=15", "hold 14 frames", '"total_frames": 14')
    ),
    "nan-action": (
        PLAIN, _set_value(ACTION, 1, 2, np.nan),
        (DATA_FILE, "NaN in 'action' at episode 1, frame 2", "lerobot-edit-dataset", '--operation.episode_indices "[1]"'),
    ),
    "inf-state": (
        PLAIN, _set_value(OBS_STATE, 0, 5, np.inf),
        (DATA_FILE, "inf in 'observation.state' at episode 0, frame 5", "delete_episodes", '"[0]"'),
    ),
    "nan-video-dataset": (
        VIDEO, _set_value(OBS_EE_POSE, 0, 0, np.nan), (DATA_FILE, "NaN in 'observation.ee_pose'", "lerobot-edit-dataset")
    ),
    "v21": (
        PLAIN, _as_v21,
        ("LeRobot v2.1 dataset", "codebase_version 'v2.1'", "meta/episodes.jsonl",
         "python -m lerobot.scripts.convert_dataset_v21_to_v30", "--push-to-hub=false", "_old"),
    ),
}  # fmt: skip
SHOWN_BY_VIEW = {
    "nan-action",
    "inf-state",
    "nan-video-dataset",
}  # the viewer draws NaN, it does not refuse it


def broken(name: str) -> str:
    return f"data/broken/{name}"


def _bad_data_cases() -> dict[str, Bad]:
    cases = {}
    for name, (_, _, expect) in BROKEN.items():
        root = broken(name)
        cases[f"data-{name}-annotate"] = bad(
            "annotate", ["--root", root, "--output-root", "out/a"], "--root", *expect
        )
        cases[f"data-{name}-train"] = bad(
            "lerobot-train",
            [*TRAIN[:2], f"--dataset.root={root}", *TRAIN[3:]],
            f"--dataset.root {root}",
            *expect,
        )
        if name not in SHOWN_BY_VIEW:
            cases[f"data-{name}-view"] = bad(
                "view", ["--root", root, "--output-dir", "out/v"], "--root", *expect
            )
    return cases


CASES.update(_bad_data_cases())
CASES.update({
    # PLAIN's episodes have 8 and 6 frames; the chunk and the history window are 20 by default.
    "data-short-chunk-train": bad(
        "lerobot-train", [*TRAIN, *TINY, "--policy.history_length=4"], "episode 1", DATA_FILE, "6 frames",
        "--policy.chunk_size=20", "to at most 6", '--operation.episode_indices "[0, 1]"',
    ),
    "data-short-history-train": bad(
        "lerobot-train", [*TRAIN, *TINY, "--policy.chunk_size=4"], "episode 1", "--policy.history_length=20",
        "to at most 6", "lerobot-edit-dataset",
    ),
    "data-short-selected-train": bad(
        "lerobot-train", [*TRAIN, *TINY, "--policy.chunk_size=4", "--policy.history_length=7", "--dataset.episodes=[1]"],
        "episode 1", "6 frames", "--policy.history_length=7", '"[1]"',
    ),
    "data-no-toggle-annotate": bad(
        "annotate", ["--root", NO_TOGGLE, "--output-root", "out/a"], "--gripper-index 7", "never toggles",
        "spans [0, 0.2]", "--allow-no-toggles", "nothing was written",
    ),
    "installed-data-video-cut-train": bad(
        "lerobot-train", [*TRAIN[:2], f"--dataset.root={broken('video-cut')}", *TRAIN[3:]], VIDEO_FILE, "cut short",
        installed=True,
    ),
    "installed-data-nan-annotate": bad(
        "annotate", ["--root", broken("nan-action"), "--output-root", "out/a"], DATA_FILE, "NaN in 'action'",
        installed=True,
    ),
    "installed-data-v21-view": bad(
        "view", ["--root", broken("v21"), "--output-dir", "out/v"], "convert_dataset_v21_to_v30", installed=True
    ),
})  # fmt: skip

SCRIPTS = {
    "record": "lerobot-ghcbc-record",
    "annotate": "lerobot-ghcbc-annotate",
    "view": "lerobot-ghcbc-view",
}


def _tiny_dataset(
    root: Path, annotated: bool, legacy: bool = False, video: bool = False, gripper: float | None = None
) -> None:
    """Two short episodes; `annotated`: our layout with annotations (`legacy`: under their earlier
    keys), else another robot's (4-D state; with a constant `gripper` command, an 8-D action);
    `video`: the camera as a video."""
    state_dim = 8 if annotated else 4
    action_dim = 8 if annotated or gripper is not None else state_dim
    camera = OBS_WRIST_IMAGE if annotated else "observation.image"
    features = {
        camera: {
            "dtype": "video" if video else "image",
            "shape": (32, 32, 3),
            "names": ["height", "width", "channels"],
        },
        OBS_STATE: {"dtype": "float32", "shape": (state_dim,), "names": None},
        ACTION: {"dtype": "float32", "shape": (action_dim,), "names": None},
    }
    if annotated:
        features[OBS_EE_POSE] = {"dtype": "float32", "shape": (8,), "names": None}
    rng = np.random.default_rng(0)
    episodes = []
    for length in (8, 6):
        ep = {k: rng.normal(size=(length, {OBS_EE_POSE: 8, ACTION: action_dim}.get(k, state_dim))).astype(np.float32)
              for k in (OBS_STATE, ACTION, OBS_EE_POSE)}  # fmt: skip
        ep[ACTION][:, -1] = np.arange(length) >= 3 if gripper is None else np.linspace(0, gripper, length)
        if annotated:
            notes = segment_annotations(ep[ACTION][:, -1], ep[OBS_STATE], ep[OBS_EE_POSE])
            old = {new: old for old, new in LEGACY_ANNOTATION_KEYS.items()}
            ep.update({old[k] if legacy else k: v for k, v in notes.items()})
        episodes.append(ep)
    if annotated:
        keys = [k for k in (*ANNOTATION_KEYS, *LEGACY_ANNOTATION_KEYS) if k in episodes[0]]
        features.update({k: {"dtype": "float32", "shape": (episodes[0][k].shape[1],), "names": None}
                         for k in keys})  # fmt: skip
    ds = LeRobotDataset.create("local/tiny", fps=10, features=features, root=root, use_videos=video)
    for ep in episodes:
        for t in range(len(ep[ACTION])):
            frame = {k: v[t] for k, v in ep.items() if k in features}
            ds.add_frame({**frame, camera: rng.integers(0, 256, (32, 32, 3), dtype=np.uint8), "task": "t"})
        ds.save_episode()
    ds.finalize()


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    ws = tmp_path_factory.mktemp("bad_inputs")
    _tiny_dataset(ws / PLAIN, annotated=True)
    _tiny_dataset(ws / BARE, annotated=False)
    _tiny_dataset(ws / LEGACY, annotated=True, legacy=True)
    _tiny_dataset(ws / VIDEO, annotated=True, video=True)
    _tiny_dataset(ws / NO_TOGGLE, annotated=False, gripper=0.2)
    for name, (source, breaks, _) in BROKEN.items():
        shutil.copytree(ws / source, ws / broken(name))
        breaks(ws / broken(name))
    (ws / BARE / "notes.txt").write_text("not written by LeRobot")  # so --overwrite must refuse it
    (ws / NOTES).mkdir()
    (ws / NOTES / "thesis.tex").write_text("irreplaceable")
    (ws / FILE).write_text("a plain file")
    # A checkpoint config that fits the Sawyer env, so the eval cases fail only for their bad flag.
    GHCBCConfig(
        vision_backbone="small_cnn",
        input_features={
            OBS_WRIST_IMAGE: PolicyFeature(type=FeatureType.VISUAL, shape=(3, 120, 160)),
            OBS_STATE: PolicyFeature(type=FeatureType.STATE, shape=(8,)),
            OBS_EE_POSE: PolicyFeature(type=FeatureType.STATE, shape=(8,)),
        },
        output_features={ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(8,))},
    ).save_pretrained(ws / CKPT)
    return ws


def tree_hashes(root: Path) -> dict[str, str]:
    """sha256 of every file and a marker for every directory under `root`, except `out/`."""
    hashes = {}
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root).as_posix()
        if rel == "out" or rel.startswith("out/"):
            continue
        hashes[rel] = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else "dir"
    return hashes


def _in_process(case: Bad, monkeypatch: pytest.MonkeyPatch) -> int:
    if case.cli in ("lerobot-train", "lerobot-eval"):
        # The parse-time cases fail inside the CLI's `lerobot.configs.parser.wrap`, before any work.
        if case.cli == "lerobot-train":
            from lerobot.scripts.lerobot_train import train as entry
        else:
            from lerobot.scripts.lerobot_eval import eval_main as entry
        monkeypatch.setattr(sys, "argv", [case.cli, *case.argv])
        main = entry
    else:
        module = {"record": record, "annotate": annotate, "view": view, "presets": presets,
                  "contact_sheet": contact_sheet}[case.cli]  # fmt: skip

        def main() -> int:
            return module.main(list(case.argv))

    try:
        return main()
    except SystemExit as e:  # as the interpreter ends a process: a str code is printed, exit status 1
        if isinstance(e.code, str):
            print(e.code, file=sys.stderr)
            return 1
        return e.code or 0


def _installed(case: Bad, cwd: Path) -> tuple[int, str]:
    if case.cli == "presets":
        cmd = [sys.executable, "-m", "lerobot_ghcbc.presets", *case.argv]
    else:
        cmd = [str(BIN / SCRIPTS.get(case.cli, case.cli)), *case.argv]
    env = {
        **os.environ,
        "HF_HUB_OFFLINE": "1",
        "WANDB_MODE": "disabled",
        "HF_LEROBOT_HOME": str(cwd / "out/hf"),
    }
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)
    return proc.returncode, proc.stdout + proc.stderr


def _slow(case: Bad) -> bool:
    return case.installed or case.cli in ("lerobot-train", "lerobot-eval")


@pytest.mark.parametrize(
    "name",
    # the installed console scripts each start a Python and import LeRobot (~5-8 s), and LeRobot's
    # train / eval entry points in process build a dataset, policy or env (~1-3 s): the slow tier
    [pytest.param(n, marks=pytest.mark.slow) if _slow(CASES[n]) else n for n in sorted(CASES)],
)
def test_bad_input(name: str, workspace: Path, monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    case = CASES[name]
    monkeypatch.chdir(workspace)
    monkeypatch.setenv("HF_LEROBOT_HOME", str(workspace / "out/hf"))  # keep LeRobot's defaults inside too
    before = tree_hashes(workspace)
    if case.installed:
        rc, output = _installed(case, workspace)
    else:
        rc = _in_process(case, monkeypatch)
        output = capsys.readouterr().err
    lines = output.strip().splitlines()
    assert rc != 0, f"{name} exited 0:\n{output[-3000:]}"
    assert lines, f"{name} printed nothing"
    last = lines[-1]
    assert "Traceback" not in output, f"{name} printed a traceback:\n{output[-3000:]}"
    for text in case.expect:
        assert text in last, f"{name}: {text!r} not in the last line {last!r}"
    assert tree_hashes(workspace) == before, f"{name} changed files outside out/"


def test_at_least_eighty_cases_over_every_cli() -> None:
    assert len(CASES) >= 80
    assert {case.cli for case in CASES.values()} == {
        "record", "annotate", "view", "presets", "contact_sheet", "lerobot-train", "lerobot-eval"
    }  # fmt: skip

"""Stage `record`: 50 expert demos per task in the EE action space (GHCBC and its rows train on
them, the blind floor replays them), and in the joint space where a listed policy trains on it
(ACT, row 1); the same seeds."""

from __future__ import annotations

import json
from pathlib import Path

from experiments.reproduce.common import DEMO_SEED, Args, bin_, dataset_root, pairs, run, space_of


def stage_record(a: Args) -> None:
    for task in a.tasks:
        needed = {"ee_pose", *(space_of(pol) for t, pol in pairs(a) if t == task)}
        for space in [s for s in ("ee_pose", "joint") if s in needed]:
            root = dataset_root(a, task, space)
            if (root / "meta" / "info.json").exists():
                check_recorded_world(a, task, root)
                print(f"[record] {root} exists, skipping")
                continue
            cmd = [
                bin_("lerobot-ghcbc-record"),
                "--task",
                task,
                "--action-space",
                space,
                "--num-episodes",
                str(a.num_episodes),
                "--root",
                str(root),
                "--seed",
                str(DEMO_SEED),
            ]
            if a.episode_length is not None:
                cmd += ["--episode-length", str(a.episode_length)]
            if a.cameras is not None:
                cmd += ["--cameras", a.cameras]
            if a.carry_height is not None and task == "sort":
                cmd += ["--carry-height", str(a.carry_height)]
            run(cmd, a.dry_run)


def check_recorded_world(a: Args, task: str, root: Path) -> None:
    """Refuse to reuse demos recorded under another --carry-height / --episode-length / --cameras."""
    info_path = root / "meta" / "ghcbc_recording.json"
    info = json.loads(info_path.read_text()) if info_path.exists() else {}
    asked = {"--episode-length": a.episode_length, "--cameras": a.cameras}
    if task == "sort":
        asked["--carry-height"] = a.carry_height
    have = {
        "--episode-length": info.get("episode_length"),
        "--carry-height": info.get("expert_options", {}).get("carry_height"),
        "--cameras": ",".join(info.get("cameras") or ["wrist"]),
    }
    for flag, value in asked.items():
        if value is not None and value != have[flag]:
            raise SystemExit(
                f"{flag} {value}: {root} was recorded with {have[flag] or 'the default'}; "
                "pass another --data-dir (and --runs-dir, --results-dir) for this world"
            )

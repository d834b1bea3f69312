"""Does the wrist camera see where the grasped object must go, once the demos have grasped it?

    python -m experiments.diagnostics.target_visibility --root data/sort_ee_pose
    python -m experiments.diagnostics.target_visibility --root data/basketball_ee_pose

The grasp is a gripper toggle, which empties GHCBC's history (paper, Sec. III), so after it the
policy knows where the goal is (sort: the target box; basketball: the hoop) only if the current
wrist image shows it. For every demo this replays the recorded joint angles in the scene of its
seed (no rendering: the goal's opening is projected through the wrist camera's pinhole, occlusion
by the fingers and the object ignored) and reports, per phase, in how many demos the goal's centre
and its whole opening are in the frame. "If carried at H" moves the camera of the lift-off frame
straight up so the pinch point is H above the table; --fovy asks the same of a wider or narrower
camera. Writes --output (JSON).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import mujoco
import numpy as np
import pyarrow.parquet as pq

from experiments.diagnostics import require_recording
from lerobot_ghcbc.constants import WRIST_CAMERA
from lerobot_ghcbc.envs.sawyer_env import SawyerEnv
from lerobot_ghcbc.world import ARM_JOINTS, WRIST_IMAGE_SIZE

LIFT_MM = 20  # the block counts as lifted once the pinch point is this far above its grasp height
CARRY_MM = 20  # the carry has started once the pinch point is this far (xy) from the grasp point
HEIGHTS = (0.20, 0.30, 0.40, 0.50)  # m, pinch-point heights for "if carried at H"


def goal_opening(env: SawyerEnv, task: str) -> np.ndarray:
    """(5, 3), world frame: the centre and four points of the opening the object must enter (the
    task's own `goal_opening`: the target box's rim for sort, the hoop's rim for basketball)."""
    state = env.privileged_state()
    if "goal_opening" not in state:
        raise ValueError(
            f"--root: recorded task {task!r} has no object to carry; use a sort or basketball dataset."
        )
    return state["goal_opening"]


def project(points: np.ndarray, cam_pos: np.ndarray, cam_mat: np.ndarray, fovy_deg: float) -> np.ndarray:
    """(n, 3): image column, row (pixels of the wrist image, may lie outside it) and depth (m).

    MuJoCo cameras look along their -z with y up; fovy is the vertical field of view.
    """
    d = (points - cam_pos) @ cam_mat  # camera frame
    depth = -d[:, 2]
    height, width = WRIST_IMAGE_SIZE
    focal = height / 2 / np.tan(np.deg2rad(fovy_deg) / 2)  # pixels
    with np.errstate(divide="ignore", invalid="ignore"):
        col = width / 2 + focal * d[:, 0] / depth
        row = height / 2 - focal * d[:, 1] / depth
    return np.c_[col, row, depth]


def in_view(points: np.ndarray, cam_pos: np.ndarray, cam_mat: np.ndarray, fovy_deg: float) -> np.ndarray:
    """Which points fall inside the wrist image."""
    col, row, depth = project(points, cam_pos, cam_mat, fovy_deg).T
    height, width = WRIST_IMAGE_SIZE
    return (depth > 0) & (col >= 0) & (col <= width) & (row >= 0) & (row <= height)


def _median(rows: list[dict], key: str) -> float | None:
    values = [r[key] for r in rows if r[key] is not None]
    return float(np.median(values)) if values else None


def analyse(root: Path, fovy: float | None = None) -> dict:
    recording = json.loads((root / "meta" / "ghcbc_recording.json").read_text())
    task = recording["task"]
    table = pq.read_table(sorted((root / "data").rglob("*.parquet")))
    episodes = np.asarray(table["episode_index"])
    joints = np.stack(table["observation.state"].to_numpy(zero_copy_only=False))[:, : len(ARM_JOINTS)]
    ee = np.stack(table["observation.ee_pose"].to_numpy(zero_copy_only=False))
    grip_cmd = np.stack(table["action"].to_numpy(zero_copy_only=False))[:, -1]

    env = SawyerEnv(task=task, action_space="joint")
    model, data = env.model, env.data
    qadr = [model.joint(j).qposadr[0] for j in ARM_JOINTS]
    cam = model.camera(WRIST_CAMERA).id
    fovy = float(model.cam_fovy[cam]) if fovy is None else fovy
    phases = ("start", "close", "lift_off", "carry_start")
    rows = []
    for ep, seed in enumerate(recording["seeds"]):
        idx = np.flatnonzero(episodes == ep)
        env.reset(seed=int(seed))
        rim = goal_opening(env, task)

        def view(i: int, tcp: np.ndarray | None = None, rim: np.ndarray = rim) -> np.ndarray:
            """Which rim points the wrist camera sees with the arm at frame i, or with the hand of
            frame i translated so the pinch point is at `tcp`."""
            data.qpos[qadr] = joints[i]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_camlight(model, data)  # cam_xpos / cam_xmat are not set by mj_kinematics
            pos = data.cam_xpos[cam].copy()
            if tcp is not None:
                pos += tcp - ee[i, :3]
            return in_view(rim, pos, data.cam_xmat[cam].reshape(3, 3), fovy)

        close = idx[np.argmax(grip_cmd[idx] > 0.5)]
        after = idx[idx >= close]
        lift = after[np.argmax(ee[after, 2] > ee[close, 2] + LIFT_MM / 1000)]
        moved = np.linalg.norm(ee[after, :2] - ee[close, :2], axis=1) > CARRY_MM / 1000
        carry = after[np.argmax(moved)]
        frames = dict(zip(phases, (idx[0], close, lift, carry), strict=True))
        seen = {p: view(i) for p, i in frames.items()}
        release = after[np.argmax(grip_cmd[after] <= 0.5)]
        first_seen = next((i for i in after if i < release and view(i)[0]), None)
        # The rise is the same whatever the scene; where to head matters from the carry's start.
        seen_in_carry = next((i for i in after if carry <= i < release and view(i)[0]), None)
        # What if the carry ran straight at height h from above the grasp to above the release point?
        path_s = np.linspace(0.0, 1.0, 51)
        path = path_s[:, None] * (ee[release, :2] - ee[close, :2]) + ee[close, :2]
        blind = {
            h: next((s for s, xy in zip(path_s, path, strict=True) if view(lift, np.r_[xy, h])[0]), 1.0)
            for h in HEIGHTS
        }
        rows.append(
            {
                "episode": ep,
                "seed": int(seed),
                "centre_in_view": {p: bool(v[0]) for p, v in seen.items()},
                "opening_in_view": {p: bool(v[1:].all()) for p, v in seen.items()},
                "steps_close_to_centre_seen": None if first_seen is None else int(first_seen - close),
                "steps_close_to_release": int(release - close),
                "steps_carry_start_to_centre_seen": None
                if seen_in_carry is None
                else int(seen_in_carry - carry),
                "steps_carry_start_to_release": int(release - carry),
                "centre_in_view_if_carried_at": {
                    f"{h:.2f}": bool(view(lift, np.r_[ee[close, :2], h])[0]) for h in HEIGHTS
                },
                "blind_fraction_of_carry_if_at": {f"{h:.2f}": blind[h] for h in HEIGHTS},
            }
        )
    env.close()
    n = len(rows)
    waits = [r["steps_close_to_centre_seen"] for r in rows if r["steps_close_to_centre_seen"] is not None]
    return {
        "root": str(root),
        "task": task,
        "n_episodes": n,
        "fovy_deg": fovy,
        "centre_in_view": {p: sum(r["centre_in_view"][p] for r in rows) for p in phases},
        "opening_in_view": {p: sum(r["opening_in_view"][p] for r in rows) for p in phases},
        "centre_seen_before_release": len(waits),
        "steps_close_to_centre_seen_median": float(np.median(waits)) if waits else None,
        "steps_close_to_release_median": float(np.median([r["steps_close_to_release"] for r in rows])),
        "steps_carry_start_to_centre_seen_median": _median(rows, "steps_carry_start_to_centre_seen"),
        "steps_carry_start_to_release_median": _median(rows, "steps_carry_start_to_release"),
        "centre_in_view_at_lift_off_if_carried_at": {
            f"{h:.2f}": sum(r["centre_in_view_if_carried_at"][f"{h:.2f}"] for r in rows) for h in HEIGHTS
        },
        "blind_fraction_of_carry_if_at_median": {
            f"{h:.2f}": float(np.median([r["blind_fraction_of_carry_if_at"][f"{h:.2f}"] for r in rows]))
            for h in HEIGHTS
        },
        "episodes": rows,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", type=Path, default=Path("data/sort_ee_pose"))
    parser.add_argument("--fovy", type=float, default=None, help="what-if vertical field of view (deg)")
    parser.add_argument(
        "--output", type=Path, default=None, help="default: results/<task>_goal_visibility.json"
    )
    args = parser.parse_args()
    require_recording(args.root)
    if args.fovy is not None and not 0 < args.fovy < 180:
        raise SystemExit(f"--fovy {args.fovy}: must be in (0, 180) degrees; omit it for the MJCF's camera.")
    result = analyse(args.root, args.fovy)
    if args.output is None:
        args.output = Path("results") / f"{result['task']}_goal_visibility.json"
    args.output.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.output.with_suffix(".tmp")
    tmp.write_text(json.dumps(result, indent=2) + "\n")
    tmp.replace(args.output)
    n = result["n_episodes"]
    print(
        f"{n} demos of {args.root}, fovy {result['fovy_deg']:g} deg; "
        "goal in the wrist image (centre / whole opening):"
    )
    for p in result["centre_in_view"]:
        print(f"  {p:12s} {result['centre_in_view'][p]:3d} / {result['opening_in_view'][p]:3d} of {n}")
    print(
        f"  steps from the grasp toggle until the centre is first in view, median: "
        f"{result['steps_close_to_centre_seen_median']} (in {result['centre_seen_before_release']} demos), "
        f"until the release toggle: {result['steps_close_to_release_median']}"
    )
    print(
        f"  steps from the carry's start (the hand moving towards the goal) until the centre is in view, "
        f"median: {result['steps_carry_start_to_centre_seen_median']}, "
        f"until the release toggle: {result['steps_carry_start_to_release_median']}"
    )
    print(
        "  centre in view at lift-off if the pinch point were at H (m):",
        ", ".join(f"{h}: {c}" for h, c in result["centre_in_view_at_lift_off_if_carried_at"].items()),
    )
    print(
        "  median share of a straight carry at H (m) before the centre is in view:",
        ", ".join(f"{h}: {c:.2f}" for h, c in result["blind_fraction_of_carry_if_at_median"].items()),
    )
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()

"""Where the demos rest, and whether an evaluated policy stops there.

    python -m experiments.diagnostics.action_lead --root data/basketball_ee_pose --videos \\
        outputs/inference_variants/basketball/newest_every_step/basketball/default/videos \\
        outputs/inference_variants/basketball/ensemble_m0.01/basketball/default/videos

The experts' demos are chains of minimum-jerk segments that each start and end at rest, so the
recorded EE target a_t leads the pose p_t by only a few mm at the episode start, at every segment
boundary and while the gripper closes, against tens of mm mid-segment. A policy that executes only
the first action of a chunk predicted from a resting observation commands about the resting pose,
sees the same observation again and stays: a fixed point. Temporal ensembling and chunk execution
also execute predictions made earlier for later steps, which move.

This reports, over the demos, the lead |a_t - p_t| (position, mm) at the first steps and the rest
runs (>= MIN_RUN consecutive steps with a lead under --rest-mm); and, for each --videos folder of
lerobot-eval episodes, the share of its steps the scene stands still (mean grey-level change between
frames STRIDE steps apart under STILL) and its longest still run. Writes --output (JSON).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import av
import numpy as np
import pyarrow.parquet as pq

MIN_RUN = 3  # steps: shorter dips below --rest-mm are the turn-around of one segment into the next
START_STEPS = 5  # lead reported for the first steps of every demo
STRIDE = 5  # steps between the frames compared
STILL = 0.05  # mean |grey change| (0-255) under which the scene stands still: measured 0.00-0.01
# between frames of a resting scene in this renderer's videos, 0.1-2 while the arm moves


def _runs(flags: np.ndarray, min_run: int) -> list[tuple[int, int]]:
    """[start, end) of every run of >= min_run consecutive True flags."""
    padded = np.concatenate([[False], flags, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(int)))
    return [(int(s), int(e)) for s, e in zip(edges[::2], edges[1::2], strict=True) if e - s >= min_run]


def rest_runs(lead_mm: np.ndarray, rest_mm: float, min_run: int = MIN_RUN) -> list[tuple[int, int]]:
    """[start, end) of every run of >= min_run consecutive steps with lead_mm < rest_mm."""
    return _runs(lead_mm < rest_mm, min_run)


def motion(frames: np.ndarray, stride: int = STRIDE, still: float = STILL) -> dict:
    """Still share and longest still run of one episode's (T, H, W) grey frames."""
    if len(frames) <= stride:
        return {
            "frames": len(frames),
            "still_share": None,
            "longest_still_steps": 0,
            "longest_still_from": None,
            "never_leaves_start": False,
        }
    change = np.abs(frames[stride:].astype(np.float32) - frames[:-stride]).mean(axis=(1, 2))
    runs = _runs(change < still, 1)
    start, end = max(runs, key=lambda r: r[1] - r[0], default=(None, None))
    longest = 0 if start is None else end - start + stride
    return {
        "frames": len(frames),
        "still_share": round(float((change < still).mean()), 3),
        "longest_still_steps": longest,
        "longest_still_from": start,
        # still from the first compared frames (a reset settles in them) to about the end
        "never_leaves_start": start is not None and start <= stride and longest >= 0.9 * len(frames),
    }


def demo_leads(root: Path, rest_mm: float) -> dict:
    table = pq.read_table(sorted((root / "data").rglob("*.parquet")))
    episodes = np.asarray(table["episode_index"])
    action = np.stack(table["action"].to_numpy(zero_copy_only=False))
    pose = np.stack(table["observation.ee_pose"].to_numpy(zero_copy_only=False))
    lead = np.linalg.norm(action[:, :3] - pose[:, :3], axis=1) * 1000.0
    starts, runs, shares, peaks = [], [], [], []
    for ep in np.unique(episodes):
        ep_lead = lead[episodes == ep]
        starts.append(ep_lead[:START_STEPS])
        ep_runs = rest_runs(ep_lead, rest_mm)
        runs.append(len(ep_runs))
        shares.append(sum(e - s for s, e in ep_runs) / len(ep_lead))
        peaks.append(ep_lead.max())
    return {
        "n_demos": len(runs),
        "rest_mm": rest_mm,
        "min_run_steps": MIN_RUN,
        "median_lead_mm_at_step": [round(float(x), 2) for x in np.median(np.stack(starts), axis=0)],
        "median_peak_lead_mm": round(float(np.median(peaks)), 1),
        "median_rest_runs_per_demo": float(np.median(runs)),
        "median_rest_share": round(float(np.median(shares)), 3),
    }


def video_motion(folder: Path) -> dict:
    episodes = []
    for path in sorted(folder.rglob("*.mp4")):
        with av.open(str(path)) as container:
            frames = np.stack([f.to_ndarray(format="gray") for f in container.decode(video=0)])
        episodes.append({"video": path.name, **motion(frames)})
    shares = [e["still_share"] for e in episodes if e["still_share"] is not None]
    return {
        "videos": str(folder),
        "n_episodes": len(episodes),
        "n_still_over_half": sum(s > 0.5 for s in shares),
        "n_never_leave_start": sum(e["never_leaves_start"] for e in episodes),
        "median_still_share": float(np.median(shares)) if shares else None,
        "episodes": episodes,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", type=Path, default=Path("data/basketball_ee_pose"))
    parser.add_argument("--videos", type=Path, nargs="*", default=[], help="lerobot-eval video folders")
    parser.add_argument("--rest-mm", type=float, default=3.0, help="lead under which a demo step rests")
    parser.add_argument("--output", type=Path, default=None, help="default: results/<task>_action_lead.json")
    args = parser.parse_args()
    meta = args.root / "meta" / "ghcbc_recording.json"
    if not meta.is_file():
        raise SystemExit(
            f"--root {args.root}: no meta/ghcbc_recording.json; record it with lerobot-ghcbc-record."
        )
    recording = json.loads(meta.read_text())
    if recording["action_space"] != "ee_pose":
        raise SystemExit(
            f"--root {args.root}: action space {recording['action_space']!r}; the lead is measured on "
            "EE-pose targets, pass the task's *_ee_pose recording (same seeds, same expert)."
        )
    if args.rest_mm <= 0:
        raise SystemExit(f"--rest-mm {args.rest_mm}: must be > 0 (mm).")
    for folder in args.videos:
        if not folder.is_dir() or not any(folder.rglob("*.mp4")):
            raise SystemExit(f"--videos {folder}: no .mp4 under it; pass a lerobot-eval videos folder.")
    result = {
        "task": recording["task"],
        "root": str(args.root),
        "demos": demo_leads(args.root, args.rest_mm),
        "stride_steps": STRIDE,
        "still_grey_change": STILL,
        "evaluations": [video_motion(folder) for folder in args.videos],
    }
    output = args.output or Path("results") / f"{recording['task']}_action_lead.json"
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(result, indent=2) + "\n")
    tmp.replace(output)
    demos = result["demos"]
    print(
        f"{demos['n_demos']} demos: lead at steps 0-{START_STEPS - 1} {demos['median_lead_mm_at_step']} mm "
        f"(peak {demos['median_peak_lead_mm']} mm); {demos['median_rest_runs_per_demo']:g} rest runs per demo, "
        f"{demos['median_rest_share']:.0%} of the steps"
    )
    for ev in result["evaluations"]:
        share = ev["median_still_share"]
        print(
            f"{ev['videos']}: {ev['n_episodes']} episodes, {ev['n_never_leave_start']} never leave the start, "
            f"{ev['n_still_over_half']} stand still over half their steps, "
            f"median still share {'n/a' if share is None else f'{share:.0%}'}"
        )
    print(f"wrote {output}")


if __name__ == "__main__":
    main()

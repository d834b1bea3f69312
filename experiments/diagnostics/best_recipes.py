"""Two policies on one task, each with its own best recipe (chosen on its own validation seeds), set
against each other on the test seeds: per training seed (paired episodes, exact McNemar) and over
the training seeds both were tested with (pooled success, pooled McNemar, and the per-seed
difference with its t interval over seeds, the test of a difference that survives retraining).

    python -m experiments.diagnostics.best_recipes --task basketball \\
        --a ghcbc=results/frozen_trunk/basketball_photometric_beta0_7500_frozen_steps1200/summary.json \\
        --b row1=results/basketball_frozen_batch_norm/summary.json \\
        --output results/comparison/basketball_two_stage_vs_row1.json \\
        --label "photometric β = 0 stage (7500 steps), then 1200 frozen-trunk steps"

Each side is POLICY=SUMMARY, a summary.json the driver's collect wrote (its `per_seed` records);
a seed tested for one side only is listed, not compared. One recipe for both policies would
compare a policy's recipe with the other's worst case: a recipe is chosen per policy.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
from pathlib import Path
from typing import Any

from experiments.reproduce.common import REPO, TEST_SEED, rel
from experiments.reproduce.results import write_atomic
from experiments.reproduce.seeds import tested_points
from experiments.reproduce.stats import Paired, mcnemar_exact, p_stored, paired, pooled, seed_difference


def side(spec: str, task: str) -> tuple[str, Path, dict[str, Any]]:
    """(policy, summary file, its entry for `task`) of one side, ``POLICY=SUMMARY``."""
    policy, sep, path = spec.partition("=")
    if not sep or not policy or not path:
        raise SystemExit(f"--a/--b {spec!r}: expected POLICY=SUMMARY, e.g. row1=results/RUN/summary.json")
    file = Path(path) if Path(path).is_absolute() else REPO / path
    if not file.is_file():
        raise SystemExit(f"--a/--b {spec!r}: {file} does not exist; run the driver's collect first")
    entry = json.loads(file.read_text()).get(task, {}).get(policy)
    if not entry or not entry.get("per_seed"):
        raise SystemExit(
            f"--a/--b {spec!r}: {rel(file)} has no per_seed records of {policy} on {task}; "
            "pass a summary.json the driver's collect wrote"
        )
    return policy, file, entry


def tested(entry: dict[str, Any]) -> dict[int, dict[str, Any]]:
    """{training seed: its record} for the seeds whose chosen checkpoint was tested."""
    return {r["seed"]: r for r in entry["per_seed"] if r.get("test")}


def recipe(entry: dict[str, Any]) -> dict[str, Any]:
    """What a side trained: the default seed's command and, for a second stage, where it started."""
    return {
        "command": entry.get("command"),
        **({"first_stage": entry["first_stage"]} if entry.get("first_stage") else {}),
    }


def seed_row(seed: int, ra: dict[str, Any], rb: dict[str, Any]) -> tuple[dict[str, Any], Paired]:
    t = paired(REPO / ra["test"]["eval_info"], REPO / rb["test"]["eval_info"], TEST_SEED)
    row = {
        "seed": seed,
        "steps": [ra["selected_step"], rb["selected_step"]],
        "pc_success": [t.pc_a, t.pc_b],
        "n_episodes": t.n_episodes,
        "discordant": [t.only_a, t.only_b],
        "p_value": p_stored(t.p_value),
        "eval_info": [ra["test"]["eval_info"], rb["test"]["eval_info"]],
    }
    return row, t


def compare(
    task: str, a: tuple[str, Path, dict[str, Any]], b: tuple[str, Path, dict[str, Any]]
) -> dict[str, Any]:
    (pa, fa, ea), (pb, fb, eb) = a, b
    ta, tb = tested(ea), tested(eb)
    both = sorted(set(ta) & set(tb))
    rows = [seed_row(s, ta[s], tb[s]) for s in both]
    report: dict[str, Any] = {
        "task": task,
        "date": dt.date.today().isoformat(),
        "test_seeds": f"{TEST_SEED}..",
        "policies": [pa, pb],
        "summaries": [rel(fa), rel(fb)],
        "recipes": [recipe(ea), recipe(eb)],
        "tested_seeds": [sorted(ta), sorted(tb)],
        "per_seed": [r for r, _ in rows],
        "test": "exact McNemar (two-sided) on seed-paired test episodes; per-seed differences with a "
        "t interval over training seeds",
    }
    if rows:
        pool = [pooled(tested_points([t[s] for s in both])) for t in (ta, tb)]
        only_a, only_b = sum(t.only_a for _, t in rows), sum(t.only_b for _, t in rows)
        report["pooled"] = {
            "pc_success": [pool[0]["pc_success"], pool[1]["pc_success"]],
            "ci95": [pool[0]["ci95"], pool[1]["ci95"]],
            "n_episodes": pool[0]["n_episodes"],
            "discordant": [only_a, only_b],
            "p_value": p_stored(mcnemar_exact(only_a, only_b)),
        }
        report["per_seed_difference"] = seed_difference([t.pc_a - t.pc_b for _, t in rows])
    return report


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", required=True, help="the task both summaries hold, e.g. basketball")
    p.add_argument("--a", required=True, help="POLICY=SUMMARY: a policy and the summary.json of its recipe")
    p.add_argument("--b", required=True, help="POLICY=SUMMARY, the other side")
    p.add_argument("--output", type=Path, required=True, help="JSON file to write")
    p.add_argument(
        "--label", help="A's recipe in a few words, for the README's table (default: the file's name)"
    )
    a = p.parse_args(argv)
    report = compare(a.task, side(a.a, a.task), side(a.b, a.task))
    if a.label:
        report["label"] = a.label
    if not report["per_seed"]:
        raise SystemExit(
            f"--a/--b: no training seed is tested on both sides (tested: {report['tested_seeds']}); "
            "test a common seed first"
        )
    a.output.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(a.output, json.dumps(report, indent=1) + "\n")
    print(json.dumps({k: report[k] for k in ("per_seed", "pooled", "per_seed_difference")}, indent=1))
    print(f"wrote {a.output.resolve().relative_to(REPO, walk_up=True)}")


if __name__ == "__main__":
    main()

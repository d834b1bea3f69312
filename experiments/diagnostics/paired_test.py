"""Two evaluations of one checkpoint (or two policies) on the same seeds, paired episode by episode.

    python -m experiments.diagnostics.paired_test \\
        --a z_mean=outputs/history/RUN/basketball/ghcbc/test_mean/007500 \\
        --b z_zero=results/history/RUN/test_prior/basketball/ghcbc/007500.json \\
        --copy-to results/history/RUN --output results/history/RUN/paired_z_mean_vs_zero.json

Each side is a lerobot-eval output folder (its eval_info.json) or an eval file already under
results/; a folder's eval_info.json is copied, repo-relative, to
``<copy-to>/<folder's parent name>/<task>/<policy>/<step>.json`` (the driver's results layout), so
the committed record backs the number. Writes both success rates, the discordant counts (episodes
only one side solved) and the exact two-sided McNemar p-value (``experiments.reproduce.stats``).
The driver's `collect` does this for the encoder's z against z = 0; this is for any other pair,
e.g. GHCBC with z = mu (``--policy.latent_sample_at_inference=false``) against z = 0.
``--count`` pairs on other outcomes than success, e.g. on sort every outcome that lifted the
target block (``--count success,wrong_box,timeout,missed_box,dropped``): did one run learn the
grasp where the other did not.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
from pathlib import Path

from experiments.reproduce.collect import copy_portable
from experiments.reproduce.common import REPO, rel
from experiments.reproduce.results import write_atomic
from experiments.reproduce.stats import SUCCESS_ONLY, episode_successes, p_stored, paired


def eval_file(spec: str, copy_to: Path | None, task: str, policy: str) -> tuple[str, Path]:
    """(label, eval file under the repo) of one side, ``LABEL=PATH``."""
    label, sep, path = spec.partition("=")
    if not sep or not label or not path:
        raise SystemExit(f"--a/--b {spec!r}: expected LABEL=PATH, e.g. z_mean=outputs/.../test_mean/007500")
    src = Path(path).resolve()
    if src.is_dir():
        info = src / "eval_info.json"
        if not info.is_file():
            raise SystemExit(
                f"--a/--b {spec!r}: {info} does not exist; pass a finished lerobot-eval output folder"
            )
        if copy_to is None:
            raise SystemExit(
                f"--a/--b {spec!r} is an output folder: pass --copy-to so its record is committed"
            )
        dst = copy_to.resolve() / src.parent.name / task / policy / f"{src.name}.json"
        copy_portable(info, dst)
        return label, dst
    if not src.is_file():
        raise SystemExit(f"--a/--b {spec!r}: {src} does not exist")
    return label, src


def counted_outcomes(spec: str, task: str) -> frozenset[str]:
    """--count's outcomes, each one of the task's (success or a failure category)."""
    if spec == "success":
        return SUCCESS_ONLY
    from lerobot_ghcbc.envs.outcomes import FAILURE_CATEGORIES, SUCCESS  # the library (torch): only here

    known = (SUCCESS, *FAILURE_CATEGORIES.get(task, ()))
    names = frozenset(n.strip() for n in spec.split(",") if n.strip())
    if not names or not names <= set(known):
        raise SystemExit(
            f"--count {spec!r}: name outcomes of {task}, comma-separated, from {', '.join(known)}"
        )
    return names


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--a", required=True, help="LABEL=PATH: an eval_info folder or an eval file")
    p.add_argument("--b", required=True, help="LABEL=PATH, the other side")
    p.add_argument("--task", default="basketball", help="for the copy's path")
    p.add_argument("--policy", default="ghcbc", help="for the copy's path")
    p.add_argument("--copy-to", type=Path, default=None, help="results folder for copies of output folders")
    p.add_argument(
        "--count",
        default="success",
        help="OUTCOME[,OUTCOME...]: the episode outcomes counted as a yes (default: success)",
    )
    p.add_argument("--output", type=Path, required=True, help="JSON file to write")
    a = p.parse_args(argv)
    counted = counted_outcomes(a.count, a.task)
    (la, fa), (lb, fb) = (eval_file(s, a.copy_to, a.task, a.policy) for s in (a.a, a.b))
    t = paired(fa, fb, counted=counted)
    seeds = sorted(set(episode_successes(fa)) & set(episode_successes(fb)))
    key = "pc_success" if counted == SUCCESS_ONLY else "pc_counted"
    report = {
        "date": dt.date.today().isoformat(),
        "seeds": f"{seeds[0]}..{seeds[-1]}",
        **({} if counted == SUCCESS_ONLY else {"counted": sorted(counted)}),
        "a": {"label": la, "eval_info": rel(fa), key: t.pc_a},
        "b": {"label": lb, "eval_info": rel(fb), key: t.pc_b},
        "n_episodes": t.n_episodes,
        "discordant": {f"{la}_only": t.only_a, f"{lb}_only": t.only_b},
        "p_value": p_stored(t.p_value),
        "test": "exact McNemar (two-sided) on the episodes' seeds",
    }
    a.output.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(a.output, json.dumps(report, indent=1) + "\n")
    print(json.dumps(report, indent=1))
    print(f"wrote {a.output.resolve().relative_to(REPO, walk_up=True)}")


if __name__ == "__main__":
    main()

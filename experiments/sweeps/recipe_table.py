"""The recipe sweep's table (results/recipe.md and docs/experiments.md), kept apart from
`recipe_sweep` so that rendering it imports neither torch nor LeRobot."""

from __future__ import annotations

BUDGET_MIN = 20.0  # the training budget each variant is scored at, CPU-minutes
TARGET = 80.0  # the success rate (%) whose CPU-minutes are reported


def markdown(entries: list[dict]) -> str:
    """One row per variant: the curve, CPU-minutes to 80 %, success at the 20-minute budget."""
    rows = [
        "| variant | policy | steps | s/step | success % by checkpoint (step: %) | best % (95 % CI) | CPU-min to 80 % | CPU-min trained (% at 20 min) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for e in entries:
        curve = ", ".join(f"{p['step']}: {p['pc_success']:.0f}" for p in e["curve"])
        to_80 = "not reached" if e["cpu_minutes_to_80"] is None else f"{e['cpu_minutes_to_80']:.1f}"
        covered = e["budget_covered_minutes"]
        at_budget = (
            f"{covered:.1f} ({e['success_at_budget']:.0f} %)"
            if covered is not None and covered >= BUDGET_MIN and e["success_at_budget"] is not None
            else f"{covered:.1f} (budget not reached)"
            if covered is not None
            else "n/a"
        )
        best = max(e["curve"], key=lambda p: (p["pc_success"], -p["step"]))
        best_cell = (
            f"{best['pc_success']:.0f} ({best['ci95'][0]:.0f}-{best['ci95'][1]:.0f}) at {best['step']}"
        )
        # A speed from the sweep's own (shared) run is no speed: marked, with the CPU-minutes from it.
        shared = " (CPU shared)" if str(e.get("seconds_per_step_measured", "")).startswith("during") else ""
        rows.append(
            f"| {e['name']} | {e['policy']} | {e['steps']} | {e['seconds_per_step'] or 'n/a'}{shared} | {curve} "
            f"| {best_cell} | {to_80} | {at_budget} |"
        )
    return "\n".join(rows) + "\n"

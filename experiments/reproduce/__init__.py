"""Reproduce the paper's comparison: GHCBC vs LeRobot's ACT and row 1 on the three Sawyer tasks, and
the sorting ablation (Table 2 rows 2-7), through LeRobot's own `lerobot-train` / `lerobot-eval`.

Every stage skips what already exists, so the pipeline can be re-run after any interruption:

    python -m experiments.reproduce record      # 50 demos per task, EE (and joint for ACT, row 1) action spaces
    python -m experiments.reproduce train       # ghcbc (EE), act and row1 (joint): same demos/steps/batch
    python -m experiments.reproduce evaluate    # every checkpoint on validation seeds 100000.. (--val-episodes)
    python -m experiments.reproduce test        # best-by-validation and final checkpoint on test seeds 200000..
    python -m experiments.reproduce blind-floor # the demos' mean trajectory replayed on the test seeds
    python -m experiments.reproduce collect     # results/summary.json, table.md, plots (every run on disk)
    python -m experiments.reproduce all         # the six above in order

`row1` is Table 2's row 1 inside the plugin (GHCBC with joint input, CVAE latent, joint dataset: the
same backbone and normalisation as ghcbc); `act` is LeRobot's ACT. Both run on every task; the
headline gap is GHCBC vs the stronger of the two. `--policies row2 row3 ...` adds ablation rows
(sorting only). `--dry-run` prints the commands instead of running them.
"""

#!/usr/bin/env bash
# The test suite, offline and headless, in the project's own environment. Extra args go to pytest.
#   bash scripts/run_tests.sh            # everything (what CI runs)
#   bash scripts/run_tests.sh --quick    # the quick tier for editing: no test marked slow, on every core
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 HF_DATASETS_OFFLINE=1 TRANSFORMERS_OFFLINE=1 WANDB_MODE=disabled
.venv/bin/ruff check src tests examples benchmarks experiments
if [ "${1:-}" = "--quick" ]; then
    shift
    # pytest-xdist: one worker per core (2 here: 1.65x faster than one, results/test_times.json)
    set -- -m "not slow" -n auto "$@"
fi
exec .venv/bin/python -m pytest "$@"

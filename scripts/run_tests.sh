#!/usr/bin/env bash
# The test suite, offline and headless, in the project's own environment. Extra args go to pytest.
#   bash scripts/run_tests.sh            # everything (what CI runs), on every core
#   bash scripts/run_tests.sh --quick    # the quick tier for editing: no test marked slow
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
export MUJOCO_GL="${MUJOCO_GL:-egl}" HF_HUB_OFFLINE=1 HF_DATASETS_OFFLINE=1 TRANSFORMERS_OFFLINE=1 WANDB_MODE=disabled
.venv/bin/ruff check src tests examples benchmarks experiments
if [ "${1:-}" = "--quick" ]; then
    shift
    set -- -m "not slow" "$@"
fi
# pytest-xdist, one worker per core: on 2 cores the whole suite in 15.1 min against 21.9 in one
# process on a slow instance (2026-12-23), the quick tier 1.9x faster (results/test_times.json)
exec .venv/bin/python -m pytest -n auto "$@"

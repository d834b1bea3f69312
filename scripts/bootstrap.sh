#!/usr/bin/env bash
# Create (or reuse) the project's virtual environment in .venv and install the package with the
# simulator and test extras. Idempotent: a second run only checks that the install is current.
set -euo pipefail
cd "$(dirname "$0")/.."

VENV="${GHCBC_VENV:-.venv}"

find_python() {
    # .python-version (3.12) makes pyenv shims resolve inside the repo; fall back to any >= 3.12.
    local candidates=("${PYTHON:-}" python3.12 python3.13 python3 "$HOME/.pyenv/versions/3.12.1/bin/python3")
    local c
    for c in "${candidates[@]}"; do
        [ -n "$c" ] || continue
        if command -v "$c" >/dev/null 2>&1 && "$c" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 12) else 1)' 2>/dev/null; then
            command -v "$c"; return 0
        fi
    done
    for c in "$HOME"/.pyenv/versions/3.1[2-9]*/bin/python3; do
        [ -x "$c" ] && { echo "$c"; return 0; }
    done
    return 1
}

if [ ! -x "$VENV/bin/python" ]; then
    PY="$(find_python)" || { echo "error: lerobot-ghcbc needs Python >= 3.12 (lerobot 0.6 requires it); none found. Install one (e.g. 'pyenv install 3.12') or set PYTHON=/path/to/python3.12." >&2; exit 1; }
    echo "[bootstrap] creating $VENV with $PY ($("$PY" --version))"
    "$PY" -m venv "$VENV"
fi

STAMP="$VENV/.ghcbc-installed"
if [ ! -f "$STAMP" ] || [ pyproject.toml -nt "$STAMP" ]; then
    echo "[bootstrap] installing lerobot_policy_ghcbc[sim,test] (first run downloads torch, several GB)"
    "$VENV/bin/python" -m pip install -q --upgrade pip
    "$VENV/bin/python" -m pip install -q -e ".[sim,test]"
    touch "$STAMP"
fi
echo "[bootstrap] ready: $VENV ($("$VENV/bin/python" --version))"

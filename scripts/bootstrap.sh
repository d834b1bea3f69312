#!/usr/bin/env bash
# Create (or reuse) the project's virtual environment in .venv and install the package with the
# simulator and test extras. Idempotent: a second run only checks that the install is current.
set -euo pipefail
cd "$(dirname "$0")/.."

VENV="${GHCBC_VENV:-.venv}"

find_python() {
    # .python-version (3.12) makes pyenv shims resolve inside the repo; fall back to any >= 3.12.
    local candidates=("${PYTHON:-}" python3.12 python3.13 python3)
    local c
    for c in "${candidates[@]}"; do
        [ -n "$c" ] || continue
        if command -v "$c" >/dev/null 2>&1 && "$c" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 12) else 1)' 2>/dev/null; then
            command -v "$c"; return 0
        fi
    done
    for c in "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.1[2-9]*/bin/python3; do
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
    if "$VENV/bin/python" -c "import torch" 2>/dev/null; then
        echo "[bootstrap] installing lerobot_policy_ghcbc[sim,test] into $VENV"
    else
        echo "[bootstrap] installing lerobot_policy_ghcbc[sim,test] into $VENV (PyTorch is several GB unless pip's cache has it)"
    fi
    # pip's warnings go to a log, shown only when the install fails.
    { "$VENV/bin/python" -m pip install -q --upgrade pip && "$VENV/bin/python" -m pip install -q -e ".[sim,test]"; } \
        >"$VENV/pip-install.log" 2>&1 || { cat "$VENV/pip-install.log" >&2; exit 1; }
    touch "$STAMP"
fi
# LeRobot's default video decoder, torchcodec, needs the system FFmpeg libraries; without them
# every LeRobot command falls back to pyav, which decodes ~3.6x slower here.
if ! "$VENV/bin/python" -c "import torchcodec.decoders" >/dev/null 2>&1; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "[bootstrap] installing the system FFmpeg libraries for torchcodec (apt-get install ffmpeg)"
        apt-get install -y -qq ffmpeg >/dev/null 2>&1 || { apt-get update -qq >/dev/null 2>&1 && apt-get install -y -qq ffmpeg >/dev/null 2>&1; } || true
    fi
    "$VENV/bin/python" -c "import torchcodec.decoders" >/dev/null 2>&1 \
        || echo "[bootstrap] torchcodec cannot load FFmpeg (install your system's ffmpeg package); videos decode with pyav, slower"
fi
echo "[bootstrap] ready: $VENV ($("$VENV/bin/python" --version)), video decoder: $("$VENV/bin/python" -m lerobot_ghcbc.datasets.video 2>/dev/null)"

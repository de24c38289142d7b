#!/usr/bin/env bash
# Creates (or reuses) a Python venv in target/plant-venv with the plant SDK of
# plant/python installed (editable, so the sources in the checkout are what
# runs) with its JSBSim extra, and prints the venv's python. Idempotent:
# rebuilt only when plant/python's requirements files or pyproject.toml changed. Safe to run
# concurrently (flock on target/plant-venv.lock).
#
#   PY="$(scripts/python-plant-env.sh)"
#   mannhil run configs/msd_mann.toml --plant-cmd "$PY examples/python/mass_spring_damper.py"
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
pkg="$root/plant/python"
venv="${CARGO_TARGET_DIR:-$root/target}/plant-venv"
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock"
flock 9
want="$(cat "$pkg/requirements.txt" "$pkg/requirements-jsbsim.txt" "$pkg/pyproject.toml" | sha256sum | cut -d' ' -f1)"
if [[ ! -x "$venv/bin/python" || "$(cat "$venv/.installed.sha256" 2>/dev/null)" != "$want" ]]; then
    rm -rf "$venv"
    "${PYTHON3:-python3}" -m venv "$venv" >&2
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
        -r "$pkg/requirements.txt" -r "$pkg/requirements-jsbsim.txt" >&2
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps -e "$pkg" >&2
    echo "$want" > "$venv/.installed.sha256"
fi
echo "$venv/bin/python"

#!/usr/bin/env bash
# Creates (or reuses) the Python venv of the FMU tests in target/fmu-venv from
# tests/fmu/requirements.txt, and prints the venv's python. Idempotent: the venv
# is rebuilt only when the requirements file changed. Safe to run concurrently
# (flock on target/fmu-venv.lock).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
req="$root/tests/fmu/requirements.txt"
venv="$root/target/fmu-venv"
mkdir -p "$root/target"
exec 9>"$root/target/fmu-venv.lock"
flock 9
want="$(sha256sum "$req" | cut -d' ' -f1)"
if [[ ! -x "$venv/bin/python" || "$(cat "$venv/.requirements.sha256" 2>/dev/null)" != "$want" ]]; then
    rm -rf "$venv"
    python3 -m venv "$venv" >&2
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$req" >&2
    echo "$want" > "$venv/.requirements.sha256"
fi
echo "$venv/bin/python"

#!/bin/sh
# Installs the one OS package building mannhil needs beyond a Rust toolchain
# (Debian/Ubuntu): libclang, with which the `fmi` crate generates its FMI
# bindings at build time (bindgen). Idempotent: does nothing when it is there.
# The tests install what they need themselves (Python venvs from the
# requirement files in the repo; Chromium through scripts/install-test-deps.sh).
set -eu
if dpkg -s libclang-dev >/dev/null 2>&1; then
    exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends libclang-dev >/dev/null
dpkg -s libclang-dev >/dev/null

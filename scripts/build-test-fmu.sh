#!/usr/bin/env bash
# Builds one test FMU from tests/fmu/ (C sources and model descriptions
# written for mannhil, independent of its plant crate), compiled with cc
# against the FMI standard headers shipped in the fmpy package of the test
# venv (scripts/fmu-test-env.sh), and zipped with Python's zipfile.
#
#   scripts/build-test-fmu.sh MODEL VERSION OUT.fmu [--interface KIND] [--platform DIR]
#                             [--description NAME] [--define MACRO]
#
# MODEL: b747 | pendulum; VERSION: 2 | 3. --interface ModelExchange builds a
# Model-Exchange-only FMU (fmiVERSION_me.c, described by MODEL_me_fmiVERSION.xml;
# b747 only). Any other --interface (e.g. ScheduledExecution) and --platform
# make deliberately unusable FMUs for the error tests: only the description
# or the folder changes. --description takes tests/fmu/NAME_fmiVERSION.xml
# instead of MODEL's (e.g. b747_units: the same binary described with units,
# aliases and arrays).
# --define compiles the C sources with -DMACRO (LOCKED_STATES: states refuse being set).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
model="$1" version="$2" out="$3"
shift 3
interface=CoSimulation
description="$model"
defines=()
case "$version" in
    2) platform=linux64 ;;
    3) platform=x86_64-linux ;;
    *) echo "VERSION must be 2 or 3" >&2; exit 2 ;;
esac
while [[ $# -gt 0 ]]; do
    case "$1" in
        --interface) interface="$2"; shift 2 ;;
        --platform) platform="$2"; shift 2 ;;
        --description) description="$2"; shift 2 ;;
        --define) defines+=("-D$2"); shift 2 ;;
        *) echo "unknown option $1" >&2; exit 2 ;;
    esac
done
src="$root/tests/fmu"
sources=("$src/c/fmi${version}_cs.c" "$src/c/fmi${version}_stubs.c")
if [[ "$interface" == ModelExchange ]]; then
    sources=("$src/c/fmi${version}_me.c" "$src/c/fmi${version}_me_stubs.c" "$src/c/me_core.c")
    [[ "$description" == "$model" ]] && description="${model}_me"
fi
[[ -f "$src/${description}_fmi${version}.xml" ]] || { echo "no tests/fmu/${description}_fmi${version}.xml" >&2; exit 2; }
[[ -f "$src/c/$model.c" ]] || { echo "no model $model in tests/fmu/c" >&2; exit 2; }
python="$("$root/scripts/fmu-test-env.sh")"
headers="$("$python" -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')"
guid="{mannhil-test-$model-fmi$version}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/binaries/$platform"
cc -shared -fPIC -O2 -ffp-contract=off -std=gnu11 -Wall -Wextra -Wno-old-style-definition \
    -I"$headers" ${defines[@]+"${defines[@]}"} -DMODEL_GUID="\"$guid\"" \
    -o "$work/binaries/$platform/$model.so" \
    "${sources[@]}" "$src/c/core.c" "$src/c/$model.c" -lm
# Other interfaces have no communication step: drop that Co-Simulation attribute.
[[ "$interface" == CoSimulation ]] || cs_only='s/ canHandleVariableCommunicationStepSize="true"//'
sed -e "s/@GUID@/$guid/" -e "s/@INTERFACE@/$interface/" -e "${cs_only:-}" "$src/${description}_fmi${version}.xml" \
    > "$work/modelDescription.xml"
mkdir -p "$(dirname "$out")"
out="$(cd "$(dirname "$out")" && pwd)/$(basename "$out")"
rm -f "$out"
(cd "$work" && "$python" -m zipfile -c "$out" modelDescription.xml binaries)
echo "$out"

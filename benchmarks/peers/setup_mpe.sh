#!/usr/bin/env bash
# Install PettingZoo with the MPE environments (package mpe2)
# in benchmarks/peers/mpe/venv. Uses only package registries.
# Idempotent: an existing venv is reused and pip skips what is installed.
# Python: $PEER_PYTHON if set, else python3 on PATH.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/mpe/venv"
python="${PEER_PYTHON:-python3}"

mkdir -p "$here/mpe"
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --upgrade pip
"$venv/bin/python" -m pip install numpy pettingzoo mpe2
"$venv/bin/python" -c "from mpe2 import simple_spread_v3; print('mpe: imports')"

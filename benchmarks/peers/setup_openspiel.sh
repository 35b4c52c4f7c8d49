#!/usr/bin/env bash
# Install OpenSpiel (a binary wheel)
# in benchmarks/peers/openspiel/venv. Uses only package registries.
# Idempotent: an existing venv is reused and pip skips what is installed.
# Python: $PEER_PYTHON if set, else python3 on PATH.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/openspiel/venv"
python="${PEER_PYTHON:-python3}"

mkdir -p "$here/openspiel"
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --upgrade pip
"$venv/bin/python" -m pip install numpy open_spiel
"$venv/bin/python" -c "import pyspiel; from open_spiel.python import rl_environment; from open_spiel.python.algorithms import tabular_qlearner; print('openspiel: imports')"

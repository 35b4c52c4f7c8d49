#!/usr/bin/env bash
# Install OpenSpiel (a binary wheel)
# in benchmarks/peers/openspiel/venv. Uses only package registries.
# Idempotent: an existing venv is reused and pip skips what is installed.
# Python: $PEER_PYTHON if set, else python3 on PATH.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/openspiel/venv"
. "$here/_venv.sh"
make_peer_venv "$venv" "import pyspiel; from open_spiel.python import rl_environment; from open_spiel.python.algorithms import tabular_qlearner; print('openspiel: imports')" \
    numpy open_spiel

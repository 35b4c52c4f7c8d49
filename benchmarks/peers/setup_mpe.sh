#!/usr/bin/env bash
# Install PettingZoo with the MPE environments (package mpe2)
# in benchmarks/peers/mpe/venv. Uses only package registries.
# Idempotent: an existing venv is reused and pip skips what is installed.
# Python: $PEER_PYTHON if set, else python3 on PATH.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/mpe/venv"
. "$here/_venv.sh"
make_peer_venv "$venv" "from mpe2 import simple_spread_v3; print('mpe: imports')" \
    numpy pettingzoo mpe2

#!/usr/bin/env bash
# Install VMAS (football) with the CPU build of torch 2.13.0 (the wheel is on disk, found through pip's find-links)
# in benchmarks/peers/vmas/venv. Uses only package registries.
# Idempotent: an existing venv is reused and pip skips what is installed.
# Python: $PEER_PYTHON if set, else python3 on PATH.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/vmas/venv"
. "$here/_venv.sh"
make_peer_venv "$venv" "import torch, vmas; print('vmas: imports')" \
    numpy "torch==2.13.0" vmas

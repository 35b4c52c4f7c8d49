#!/usr/bin/env bash
# Build every peer venv. A peer that fails (GRF needs root, apt-get and a
# compiler) is reported and the others are still built; the exit status is 1
# if any failed.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
failed=()
for peer in vmas mpe openspiel grf; do
    echo "=== $peer ==="
    if ! "$here/setup_$peer.sh"; then
        echo "=== $peer: setup FAILED ===" >&2
        failed+=("$peer")
    fi
done
if [ "${#failed[@]}" -gt 0 ]; then
    echo "failed: ${failed[*]}" >&2
    exit 1
fi
echo "all peers set up"

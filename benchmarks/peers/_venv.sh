# Shared by setup_vmas.sh, setup_mpe.sh and setup_openspiel.sh (sourced, not run).
# make_peer_venv VENV CHECK PACKAGE...: create VENV with $PEER_PYTHON (default python3) unless it
# exists, install the packages from the package registries, then run the python CHECK in it.

make_peer_venv() {
    local venv="$1" check="$2"
    shift 2
    mkdir -p "$(dirname "$venv")"
    if [ ! -x "$venv/bin/python" ]; then
        "${PEER_PYTHON:-python3}" -m venv "$venv"
    fi
    "$venv/bin/python" -m pip install --upgrade pip
    "$venv/bin/python" -m pip install "$@"
    "$venv/bin/python" -c "$check"
}

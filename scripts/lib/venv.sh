# Sourced by the install-*-readers.sh scripts: `ensure_venv VENV CHECK PACKAGE...` makes the
# Python virtual environment VENV with the PyPI packages, unless the Python code CHECK already
# runs there, and then runs CHECK (which prints the versions). Installs python3-venv from Debian
# first where it is missing (as root).
ensure_venv() {
    local venv=$1 check=$2
    shift 2
    if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c "$check" 2>/dev/null; then
        return 0
    fi
    if ! python3 -m venv --help >/dev/null 2>&1; then
        if [ "$(id -u)" -ne 0 ]; then
            echo "error: python3 with venv is needed (apt-get install python3-venv, as root)" >&2
            return 1
        fi
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        apt-get install -y -qq --no-install-recommends python3 python3-venv python3-pip >/dev/null
    fi
    rm -rf "$venv"
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check "$@"
    "$venv/bin/python" -c "$check"
}

#!/usr/bin/env bash
# The whole test suite: formatting, lints, and every test of the workspace (optimised builds).
# Python peers used by the tests are installed here, into a virtual environment under target/.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== system packages"
# iceoryx2's build generates bindings with bindgen, which loads libclang; the ROS 2 tests run
# in network namespaces made with unshare (util-linux) and ip (iproute2).
missing=()
ldconfig -p | grep -q 'libclang[-.0-9]*\.so' || missing+=(libclang-dev)
command -v ip >/dev/null || missing+=(iproute2)
command -v unshare >/dev/null || missing+=(util-linux)
# The Fast DDS operator peer of the ROS 2 tests (tests/fastdds) is built from Debian's Fast DDS
# with its code generator.
[ -e /usr/include/fastdds/dds/domain/DomainParticipant.hpp ] || missing+=(libfastrtps-dev)
command -v fastddsgen >/dev/null || missing+=(fastddsgen)
command -v g++ >/dev/null || missing+=(g++)
if [ ${#missing[@]} -gt 0 ]; then
    echo "installing ${missing[*]}"
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi

# A fresh CI build gains nothing from incremental compilation, only its bookkeeping.
if [ -n "${CI:-}" ]; then
    export CARGO_INCREMENTAL=0
fi

echo "== cargo fmt --check"
cargo fmt --all -- --check

echo "== cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings

echo "== Python peers (target/pyenv)"
# A virtual environment with the pinned packages of tests/python/requirements.txt; reused
# while the requirements are unchanged (a copy of them is kept in the environment).
PYENV=target/pyenv
REQS=tests/python/requirements.txt
if ! cmp -s "$REQS" "$PYENV/catenary-requirements.txt" || [ ! -x "$PYENV/bin/python" ]; then
    rm -rf "$PYENV"
    python3 -m venv "$PYENV"
    "$PYENV/bin/python" -m pip install --quiet --disable-pip-version-check -r "$REQS"
    cp "$REQS" "$PYENV/catenary-requirements.txt"
fi
export CATENARY_PYTHON="$PWD/$PYENV/bin/python"
"$CATENARY_PYTHON" -c 'import mcap.reader, zstandard, cantools, can, iceoryx2, cyclonedds'

echo "== cargo test"
cargo test --workspace --all-targets
cargo test --workspace --doc

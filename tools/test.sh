#!/usr/bin/env bash
# The whole test suite: formatting, lints, and every test of the workspace (optimised builds).
# Python peers used by the tests are installed here, into a virtual environment under target/.
set -euo pipefail
cd "$(dirname "$0")/.."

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
"$CATENARY_PYTHON" -c 'import mcap.reader, zstandard'

echo "== cargo test"
cargo test --workspace --all-targets
cargo test --workspace --doc

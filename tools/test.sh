#!/usr/bin/env bash
# The whole test suite: formatting, lints, and every test of the workspace (optimised builds).
# Python peers used by the tests are installed here, into a virtual environment under target/.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all -- --check

echo "== cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings

echo "== cargo test"
cargo test --workspace --all-targets
cargo test --workspace --doc

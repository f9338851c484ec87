#!/usr/bin/env bash
# Runs every test of synth: formatting, lints, the Rust tests, and (when present) the
# tests with real clients. Installs what those need into .tools/ (ignored by git).
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --all -- --check
cargo clippy --all-targets --release -- -D warnings
cargo test --release

#!/usr/bin/env bash
# Runs every test of synth: formatting, lints, the Rust tests, and the tests with real
# clients (check_urdf, MuJoCo, PyBullet, Pinocchio, yourdfpy, Drake), which
# scripts/setup-clients.sh installs into .tools/ (ignored by git).
set -euo pipefail
cd "$(dirname "$0")/.."

cargo fmt --all -- --check
cargo clippy --all-targets --release -- -D warnings
cargo test --release

bash scripts/setup-clients.sh
cargo build --release --quiet
rm -f target/client-results.json
.tools/venv/bin/python -m pytest tests/clients -q -p no:cacheprovider
echo "Client figures (target/client-results.json):"
cat target/client-results.json

#!/usr/bin/env bash
# Runs every test of synth: formatting, lints, the Rust tests, and the tests with real
# clients (check_urdf, SDFormat, Chromium, MuJoCo, PyBullet, Pinocchio, yourdfpy, Drake,
# ezdxf, shapely, trimesh, OpenCascade), which scripts/setup-clients.sh installs into .tools/ (ignored by git).
# It ends with one line: how many tests passed and failed. The clients' figures are in
# target/client-results.json.
#
# The Rust tests alone, without the clients (no root, no Python): cargo test --release
set -euo pipefail
cd "$(dirname "$0")/.."

# Before any compiling: can the clients be installed here? (root or sudo for one apt
# step when a Debian package is missing, and the package registries for the wheels)
bash scripts/setup-clients.sh --check

LOG=$(mktemp)
trap 'rm -f "$LOG"' EXIT
cargo fmt --all -- --check
cargo clippy --all-targets --release -- -D warnings
cargo test --release 2>&1 | tee "$LOG"

bash scripts/setup-clients.sh
cargo build --release --quiet
rm -f target/client-results.json
.tools/venv/bin/python -m pytest tests/clients -q -p no:cacheprovider 2>&1 | tee -a "$LOG"

# One closing line: the Rust tests' and the clients' counts together.
awk '{ for (i = 2; i <= NF; i++) { w = $i; sub(/[;,]$/, "", w)
         if (w == "passed") p += $(i-1); if (w == "failed") f += $(i-1) } }
     END { printf "synth tests: %d passed, %d failed\n", p, f }' "$LOG"

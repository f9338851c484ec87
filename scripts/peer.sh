#!/usr/bin/env bash
# Peer comparison: pylinkage 1.3 (installed into .tools/venv) against synth, side by side.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-clients.sh
.tools/venv/bin/pip install -q --disable-pip-version-check pylinkage==1.3.0
cargo build --release -q
.tools/venv/bin/python scripts/peer-pylinkage.py

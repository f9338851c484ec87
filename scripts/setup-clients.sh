#!/usr/bin/env bash
# Installs the real clients the export tests load synth's files in, into .tools/
# (ignored by git): check_urdf from Debian's liburdfdom-tools, and a Python venv with
# MuJoCo, PyBullet, Pinocchio, yourdfpy, Drake and pytest. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v check_urdf >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq liburdfdom-tools >/dev/null
  else
    sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq liburdfdom-tools >/dev/null
  fi
fi

VENV=.tools/venv
STAMP=$VENV/.synth-clients-v1
if [ ! -f "$STAMP" ]; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q --disable-pip-version-check \
    pytest==8.3.4 numpy==2.2.6 mujoco==4.0.1 pybullet==3.2.7 pin==4.1.0 \
    yourdfpy==0.0.60 drake==1.51.1
  touch "$STAMP"
fi

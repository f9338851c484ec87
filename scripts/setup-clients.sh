#!/usr/bin/env bash
# Installs the real clients the export tests load synth's files in, into .tools/
# (ignored by git): check_urdf from Debian's liburdfdom-tools, Debian's Chromium (for
# view.html), Debian's SDFormat parser (the one Gazebo converts URDF with; a small
# loader in tests/clients/sdf is built against it into .tools/), and a Python venv with MuJoCo, PyBullet, Pinocchio, yourdfpy, Drake,
# Playwright (it drives the system Chromium; it downloads no browser), ezdxf and shapely
# (the DXF files) and pytest.
# Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."

NEED=()
command -v check_urdf >/dev/null 2>&1 || NEED+=(liburdfdom-tools)
[ -x /usr/bin/chromium ] || NEED+=(chromium)
pkg-config --exists sdformat12 2>/dev/null || NEED+=(libsdformat-dev pkg-config)
command -v g++ >/dev/null 2>&1 || NEED+=(g++)
if [ ${#NEED[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${NEED[@]}" >/dev/null
  else
    sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${NEED[@]}" >/dev/null
  fi
fi

VENV=.tools/venv
STAMP=$VENV/.synth-clients-v3
if [ ! -f "$STAMP" ]; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q --disable-pip-version-check \
    pytest==8.3.4 numpy==2.2.6 mujoco==4.0.1 pybullet==3.2.7 pin==4.1.0 \
    yourdfpy==0.0.60 drake==1.51.1 playwright==1.66.0 \
    ezdxf==1.4.3 shapely==2.1.2
  touch "$STAMP"
fi

SDF=.tools/sdf_dump
if [ ! -x "$SDF" ] || [ tests/clients/sdf/sdf_dump.cc -nt "$SDF" ]; then
  mkdir -p .tools
  g++ -std=c++17 -O1 tests/clients/sdf/sdf_dump.cc $(pkg-config --cflags --libs sdformat12) -o "$SDF"
fi

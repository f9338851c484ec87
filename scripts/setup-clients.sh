#!/usr/bin/env bash
# Installs the real clients the export tests load synth's files in, into .tools/
# (ignored by git): check_urdf from Debian's liburdfdom-tools, Debian's Chromium (for
# view.html), Debian's SDFormat parser (the one Gazebo converts URDF with; a small
# loader in tests/clients/sdf is built against it into .tools/), and a Python venv with MuJoCo, PyBullet, Pinocchio, yourdfpy, Drake,
# Playwright (it drives the system Chromium; it downloads no browser), ezdxf and shapely
# (the DXF files), trimesh (the STL solids), OpenCascade as cadquery-ocp (the STEP
# assemblies) and pytest.
# Idempotent. `--check` only says, in a few seconds, whether the install can be done
# here (root or sudo for the Debian packages, the registries for the wheels), so that
# scripts/test.sh can stop before it compiles anything.
set -euo pipefail
cd "$(dirname "$0")/.."

NEED=()
command -v check_urdf >/dev/null 2>&1 || NEED+=(liburdfdom-tools)
[ -x /usr/bin/chromium ] || NEED+=(chromium)
pkg-config --exists sdformat12 2>/dev/null || NEED+=(libsdformat-dev pkg-config)
command -v g++ >/dev/null 2>&1 || NEED+=(g++)
VENV=.tools/venv
STAMP=$VENV/.synth-clients-v4

if [ "${1:-}" = "--check" ]; then
  ok=1
  if [ ${#NEED[@]} -gt 0 ] && [ "$(id -u)" != 0 ] && ! sudo -n true 2>/dev/null; then
    echo "setup: the client tests need these Debian packages: ${NEED[*]}" >&2
    echo "setup: install them as root (apt-get install ${NEED[*]}), or run as a user with sudo" >&2
    ok=0
  fi
  if [ ! -f "$STAMP" ]; then
    if ! python3 -c 'import venv, ensurepip' 2>/dev/null; then
      echo "setup: the client tests need Python 3 with venv and ensurepip (Debian: python3-venv)" >&2
      ok=0
    elif ! timeout 60 python3 -m pip download --no-deps --quiet --disable-pip-version-check -d "$(mktemp -d)" pytest==8.3.4 >/dev/null 2>&1; then
      echo "setup: cannot reach the Python package index to install the clients (about 1.7 GB of wheels)" >&2
      ok=0
    fi
  fi
  if [ "$ok" = 0 ]; then
    echo "setup: the Rust tests alone need none of this: cargo test --release" >&2
    exit 1
  fi
  exit 0
fi

if [ ${#NEED[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${NEED[@]}" >/dev/null
  else
    sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${NEED[@]}" >/dev/null
  fi
fi

if [ ! -f "$STAMP" ]; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q --disable-pip-version-check \
    pytest==8.3.4 numpy==2.2.6 mujoco==4.0.1 pybullet==3.2.7 pin==4.1.0 \
    yourdfpy==0.0.60 drake==1.51.1 playwright==1.66.0 \
    ezdxf==1.4.3 shapely==2.1.2 trimesh==5.2.5 cadquery-ocp==8.0.1.1.0
  touch "$STAMP"
fi

SDF=.tools/sdf_dump
if [ ! -x "$SDF" ] || [ tests/clients/sdf/sdf_dump.cc -nt "$SDF" ]; then
  mkdir -p .tools
  g++ -std=c++17 -O1 tests/clients/sdf/sdf_dump.cc $(pkg-config --cflags --libs sdformat12) -o "$SDF"
fi

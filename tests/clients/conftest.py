"""Fixtures for the tests with real clients: synth's outputs for the shipped templates,
and the expected positions of docs/conventions.md, computed here independently of synth."""

import json
import math
import os
import pathlib
import subprocess
import tomllib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
TEMPLATES = ["rook", "rook-initial"]
RESULTS = ROOT / "target" / "client-results.json"


def synth_binary():
    exe = ROOT / "target" / "release" / "synth"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-q"], cwd=ROOT, check=True)
    return exe


@pytest.fixture(scope="session", params=TEMPLATES)
def outputs(request, tmp_path_factory):
    """(name, output folder, design dict, report dict) for one template."""
    name = request.param
    out = tmp_path_factory.mktemp(name)
    proc = subprocess.run(
        [str(synth_binary()), str(ROOT / "templates" / f"{name}.toml"), "--out", str(out), "--quiet"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode in (0, 1), proc.stderr
    design = tomllib.loads((ROOT / "templates" / f"{name}.toml").read_text())
    report = json.loads((out / "report.json").read_text())
    return name, out, design, report


# Two designs generated from the rook by other segment lengths (fixed, so that a failure
# can be rerun): both synthesise with interference on and pass.
GENERATED = {
    "gen-a": {"foot": 62, "shin": 96},
    "gen-b": {"toe": 48, "foot": 72, "shin": 98},
}


def generated_text(name):
    """The rook's design.toml with the segment lengths of GENERATED[name]."""
    lines = []
    section = None
    for line in (ROOT / "templates" / "rook.toml").read_text().splitlines():
        stripped = line.strip()
        if stripped.startswith("["):
            section = stripped[1:].split("]")[0]
        key = stripped.split("=")[0].strip()
        if stripped.startswith("name ="):
            line = f'name = "{name.replace("-", "_")}"'
        elif section == "segments" and key in GENERATED[name]:
            line = f"{key} = {GENERATED[name][key]}"
        lines.append(line)
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="session", params=TEMPLATES + list(GENERATED))
def sim_outputs(request, tmp_path_factory):
    """(file stem, output folder, design dict, report dict) for the templates and the
    generated designs: the designs the simulators run."""
    name = request.param
    out = tmp_path_factory.mktemp(name)
    if name in GENERATED:
        path = out / f"{name}.toml"
        path.write_text(generated_text(name))
    else:
        path = ROOT / "templates" / f"{name}.toml"
    proc = subprocess.run([str(synth_binary()), str(path), "--out", str(out), "--quiet"], capture_output=True, text=True)
    # rook-initial misses max_error (thesis Table 5.2, exit 1); every design here is free
    # of interference, which is what the simulators' contacts are held to.
    assert proc.returncode in (0, 1), proc.stdout + proc.stderr
    design = tomllib.loads(path.read_text())
    report = json.loads((out / "report.json").read_text())
    assert report["interference"] == [], report["interference"]
    return design["name"], out, design, report


def postures(design):
    p = design["postures"]
    out = {"crouch": p["crouch"], "extended": p["extended"]}
    if "stand" in p:
        out["stand"] = p["stand"]
    return out


def spec_positions(design, posture):
    """docs/conventions.md: joints and the Cg in the leg frame (x forward, z up, Tmt origin), metres."""
    s = {k: v / 1000.0 for k, v in design["segments"].items()}
    t = {k: math.radians(v) for k, v in posture.items()}
    d_foot = t["tmt"]
    d_shin = d_foot - t["ankle"]
    d_thigh = d_shin + t["knee"]
    d_body = d_thigh - t["hip"]
    u = lambda a: (math.cos(a), math.sin(a))
    tmt = (0.0, 0.0)
    ankle = (tmt[0] + s["foot"] * u(d_foot)[0], tmt[1] + s["foot"] * u(d_foot)[1])
    knee = (ankle[0] + s["shin"] * u(d_shin)[0], ankle[1] + s["shin"] * u(d_shin)[1])
    hip = (knee[0] + s["thigh"] * u(d_thigh)[0], knee[1] + s["thigh"] * u(d_thigh)[1])
    cg = (hip[0] + s["hip_cg"] * u(d_body)[0], hip[1] + s["hip_cg"] * u(d_body)[1])
    return {"toe": tmt, "foot": ankle, "shin": knee, "thigh": hip, "cg": cg}


def plates(report, body):
    """The plates of a body in the stack (report.json): `shin` -> [`shin.L0`, `shin.L+1`].
    A body whose horns are in other layers is laminated: its bar is cut once per layer,
    and each horn goes with the plate of its layer (docs/fabrication.md)."""
    names = [p["name"] for p in report["stack"]["plates"] if p["name"].split(".")[0] == body]
    assert names, body
    return names


def plate(report, body):
    """The one plate of a body: `shin` -> `shin.L+2` (for the designs of one plate a body)."""
    names = plates(report, body)
    assert len(names) == 1, (body, names)
    return names[0]


def plate_with(report, body, part):
    """The plate of a body that carries a part (a horn): `shin`, `knee_out_horn` -> `shin.L+1`."""
    names = [p["name"] for p in report["stack"]["plates"] if p["name"].split(".")[0] == body and part in p["parts"]]
    assert len(names) == 1, (body, part, names)
    return names[0]


# Pin holes of each bar, from the leg's topology (docs/conventions.md): a segment its two
# joints (the toe only the Tmt: its tip is a contact, not a pin), the body bracket the hip,
# a coupler its two pins; a horn adds its far pin to its plate.
BAR_HOLES = {"body": 1, "thigh": 2, "shin": 2, "foot": 2, "toe": 1}


def plate_holes(report, name):
    """How many holes a plate of the stack has: its bar's pins, one per horn, and the
    fixings the stack puts through it (the bracket's screws, the rivet of a toe cut in two
    plates: report.json's stack pins of kind screw or rivet, docs/fabrication.md)."""
    (p,) = [p for p in report["stack"]["plates"] if p["name"] == name]
    n = sum(BAR_HOLES.get(part, 1 if part.endswith("_horn") else 2) for part in p["parts"])
    return n + sum(1 for pin in report["stack"]["pins"] if pin["kind"] != "pin" and name in pin["plates"])


def record(key, value):
    """Keeps a measured figure for the closing note (target/client-results.json)."""
    data = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    data[key] = value
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(json.dumps(data, indent=2, sort_keys=True))


def in_toe_frame(R_toe, p_toe, p):
    """A world point in the toe frame, as (x, z)."""
    d = [p[i] - p_toe[i] for i in range(3)]
    x = sum(R_toe[i][0] * d[i] for i in range(3))
    z = sum(R_toe[i][2] * d[i] for i in range(3))
    return (x, z)


LINKS = ["body", "thigh", "shin", "foot", "toe"]


def pybullet_index(p, rid, cid):
    """Joint name -> index, and "link:NAME" -> the index of the joint that carries it."""
    index = {}
    for i in range(p.getNumJoints(rid, physicsClientId=cid)):
        info = p.getJointInfo(rid, i, physicsClientId=cid)
        index[info[1].decode()] = i
        index["link:" + info[12].decode()] = i
    return index


def pinocchio_frames(model, data):
    """Each leg link's placement after forwardKinematics + updateFramePlacements."""
    return {link: (data.oMf[model.getFrameId(link)].rotation, data.oMf[model.getFrameId(link)].translation) for link in LINKS}


os.environ.setdefault("MUJOCO_GL", "disable")


def pytest_configure(config):
    # ezdxf 1.4.3 calls pyparsing's old camelCase names; pyparsing warns on every query.
    config.addinivalue_line("filterwarnings", "ignore:'\\w+' (argument is )?deprecated:Warning")

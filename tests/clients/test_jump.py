"""synth's take-off simulation against MuJoCo on synth's own MJCF (docs/jump.md).

The MJCF as written is stiff (solref 1e-4 s and solimp 0.9999 on the floor, the contact
spheres, the loops, the hold and the joint limits, a 1e-5 s step). Released from the crouch (after a hold, where the
design asks for one: the hip_hold equality, switched off with eq_active at the delay),
MuJoCo's system Cg velocity at lift-off must match synth's `jump.linkage_massed`, as
written, to 1 % and 1 deg on every hold (docs/jump.md).

Lift-off in MuJoCo is the start of the first contact-free interval of at least 1 ms:
MuJoCo's stiff contacts chatter, dropping the contact for a single 10 us step while the
toe tip still carries 8 to 12 N (seen on the rook at 0.0968 s, hip 85 deg), so the first
step without a contact is not yet the take-off.
"""

import json
import math
import re
import subprocess

import numpy as np
import pytest

from conftest import ROOT, TEMPLATES, record, synth_binary

SHORT_TOE_HOLDS = [0.0, 0.1, 0.2]


def mujoco_jump(xml, delay=0.0, refine=1.0, tmax=1.0, free_s=1e-3):
    """MuJoCo's take-off: (lift-off time from release, speed, angle from +x, hip at lift-off, tilt at release), degrees."""
    import mujoco

    if refine != 1.0:
        xml = re.sub(r'(solref(?:limit)?)="0.0001 1"', lambda m: f'{m.group(1)}="{1e-4 / refine} 1"', xml)
        xml = xml.replace('timestep="1e-5"', f'timestep="{1e-5 / refine}"')
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    hold = model.equality("hip_hold").id
    data.eq_active[hold] = 1 if delay > 0 else 0
    mujoco.mj_forward(model, data)
    body, toe, floor = model.body("body").id, model.body("toe").id, model.geom("floor").id
    hip = model.jnt_qposadr[model.joint("hip").id]
    had, tilt, cand = False, None, None
    while data.time < delay + tmax:
        if tilt is None and data.time >= delay - 1e-12:
            r = data.xmat[toe].reshape(3, 3)
            tilt = math.degrees(math.atan2(r[2, 0], r[0, 0]))
            data.eq_active[hold] = 0
        mujoco.mj_step(model, data)
        touching = any(floor in (data.contact[i].geom1, data.contact[i].geom2) for i in range(data.ncon))
        had |= touching
        if not had or data.time < delay:
            continue
        if touching:
            cand = None
            continue
        if cand is None:
            mujoco.mj_subtreeVel(model, data)
            v = data.subtree_linvel[body].copy()
            cand = {
                "t_s": data.time - delay,
                "speed_mps": float(np.hypot(v[0], v[2])),
                "angle_deg": math.degrees(math.atan2(v[2], v[0])),
                "hip_deg": math.degrees(data.qpos[hip]),
                "tilt_deg": tilt,
            }
        elif data.time - delay - cand["t_s"] >= free_s:
            return cand
    return None


def synth_run(text, name, tmp_path):
    design = tmp_path / f"{name}.toml"
    design.write_text(text)
    out = tmp_path / name
    proc = subprocess.run([str(synth_binary()), str(design), "--out", str(out), "--quiet"], capture_output=True, text=True)
    assert proc.returncode in (0, 1), proc.stderr
    return out, json.loads((out / "report.json").read_text())


def short_toe(delay, toe_mm=40):
    text = (ROOT / "templates" / "rook.toml").read_text()
    text = text.replace("toe = 54", f"toe = {toe_mm}", 1).replace('name = "rook"', 'name = "short"', 1)
    return text + f"\n[jump]\ndelay_s = {delay}\n"


def compare(label, sim, mj, mj_hip=None):
    """synth's take-off against MuJoCo's: speed to 1 %, angle and tilt to 1 deg, and the hip
    at lift-off to 3 deg, against `mj_hip` (a finer MuJoCo run) when it is given."""
    record(f"{label}.synth_linkage_massed", sim)
    record(f"{label}.mujoco", mj)
    assert mj is not None, "MuJoCo's leg never left the ground"
    assert sim["ending"] == "lift-off"
    assert abs(sim["v_mps"] - mj["speed_mps"]) / mj["speed_mps"] < 0.01, (sim["v_mps"], mj)
    assert abs(sim["angle_deg"] - mj["angle_deg"]) < 1.0, (sim["angle_deg"], mj)
    hip = mj if mj_hip is None else mj_hip
    if mj_hip is not None:
        record(f"{label}.mujoco_quarter_step", mj_hip)
        assert mj_hip is not None, "the finer MuJoCo run never left the ground"
    assert abs(sim["hip_at_liftoff_deg"] - hip["hip_deg"]) < 3.0, (sim["hip_at_liftoff_deg"], hip)
    assert abs(sim["tilt_at_release_deg"] - mj["tilt_deg"]) < 1.0, (sim["tilt_at_release_deg"], mj)


@pytest.mark.parametrize("name", TEMPLATES)
def test_templates_jump_as_mujoco_says(name, tmp_path):
    out, report = synth_run((ROOT / "templates" / f"{name}.toml").read_text(), name, tmp_path)
    mj = mujoco_jump((out / f"{name}.xml").read_text())
    compare(f"{name}.jump", report["jump"]["linkage_massed"], mj)


@pytest.mark.parametrize("delay", SHORT_TOE_HOLDS)
def test_short_toe_rook_tilts_and_jumps_as_mujoco_says(delay, tmp_path):
    # The rook with a 40 mm toe: its crouch Cg (46.4 mm with the leg's mass) is ahead of
    # the toe tip, so a hold tips it forward and lowers the take-off.
    # The hip at lift-off is where the tipped toe's last contact ends, and the hip turns
    # about 2.5 deg per ms there: MuJoCo's stiff contact leaves it early at the file's own
    # step. Measured after a 0.2 s hold (synth 79.96 deg at 85.30 ms): MuJoCo 84.81 deg at
    # its step and time constant, 82.74 at a quarter of them, 82.41 at an eighth (84.37 ms),
    # the speed within 0.2 % and the angle within 0.3 deg at each. So the hip is held to
    # MuJoCo at a quarter of the step, the rest to the file as written.
    out, report = synth_run(short_toe(delay), "short", tmp_path)
    xml = (out / "short.xml").read_text()
    mj = mujoco_jump(xml, delay)
    finer = mujoco_jump(xml, delay, refine=4.0)
    compare(f"short_toe.hold_{delay}", report["jump"]["linkage_massed"], mj, mj_hip=finer)


def test_a_46_mm_toe_after_a_long_hold_jumps_as_mujoco_says(tmp_path):
    # The 46 mm toe tips more slowly; after 0.3 s it has tipped 17 deg and slides on its
    # tip before it leaves. At MuJoCo's default impedance (solimp 0.9) the loops and the
    # contact yield when they are loaded at release, and the tipping grows the kick: a
    # long hold is where the file's stiffness shows. Tipped further (a 44 mm toe after
    # 0.3 s, 28 deg), MuJoCo's sliding toe tip bounces off the floor between steps and
    # leaves 1.6 ms before synth's (3.1 ms at a quarter of the step and the time
    # constant), 3.9 deg of hip earlier, at 0.07 % and 0.25 deg of synth's take-off.
    out, report = synth_run(short_toe(0.3, toe_mm=46), "short", tmp_path)
    mj = mujoco_jump((out / "short.xml").read_text(), 0.3)
    compare("toe_46.hold_0.3", report["jump"]["linkage_massed"], mj)


def first_part_on_floor(xml, delay, tmax=0.5):
    """MuJoCo's first contact of the floor with anything but the heel and toe-tip spheres:
    (time from the release, geom name), or None."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    hold = model.equality("hip_hold").id
    data.eq_active[hold] = 1 if delay > 0 else 0
    floor = model.geom("floor").id
    spheres = {model.geom("heel").id, model.geom("toe_tip").id}
    while data.time < delay + tmax:
        if data.time >= delay - 1e-12:
            data.eq_active[hold] = 0
        mujoco.mj_step(model, data)
        for i in range(data.ncon):
            c = data.contact[i]
            if floor in (c.geom1, c.geom2):
                other = c.geom2 if c.geom1 == floor else c.geom1
                if other not in spheres:
                    return data.time - delay, model.geom(other).name
    return None


@pytest.mark.parametrize("toe_mm,delay", [(36, 0.3), (40, 0.34)])
def test_a_part_that_meets_the_ground_ends_the_run_where_mujoco_sees_it(toe_mm, delay, tmp_path):
    # Held long enough, the leg tips until a part other than the toe comes down onto the
    # ground. synth's jump models the heel and toe-tip contacts alone, so its run ends
    # there ("fell", naming the part); MuJoCo's collision geometry is the same outlines
    # (docs/jump.md), so its first contact of the floor with a part is that part, at that
    # time. Measured: the body (body_outline_box) at -10.77 ms (36 mm, within the hold;
    # synth -10.73) and 12.43 ms (40 mm, after a 0.34 s hold; synth 12.65).
    out, report = synth_run(short_toe(delay, toe_mm=toe_mm), "short", tmp_path)
    sim = report["jump"]["linkage_massed"]
    first = first_part_on_floor((out / "short.xml").read_text(), delay)
    record(f"toe_{toe_mm}.hold_{delay}.grounded", {"synth": [sim.get("grounded"), sim.get("grounded_s")], "mujoco": first})
    assert sim["ending"] == "fell" and sim["grounded"], sim
    assert first is not None, "MuJoCo's parts never met the floor"
    t, geom = first
    assert geom.startswith(sim["grounded"]), (geom, sim["grounded"])
    assert abs(t - sim["grounded_s"]) < 1e-3, (t, sim["grounded_s"])
    assert any(sim["grounded"] in w for w in report["warnings"]), report["warnings"]


@pytest.mark.parametrize("case", ["rook", "toe_46-0.3"])
def test_the_mjcf_as_written_is_converged(case, tmp_path):
    # Twice the stiffness and half the step change the take-off by under 1 % and 1 deg:
    # a user who runs the file as it is gets the rigid model's jump.
    if case == "rook":
        out, _ = synth_run((ROOT / "templates" / "rook.toml").read_text(), "rook", tmp_path)
        xml, delay = (out / "rook.xml").read_text(), 0.0
    else:
        out, _ = synth_run(short_toe(0.3, toe_mm=46), "short", tmp_path)
        xml, delay = (out / "short.xml").read_text(), 0.3
    a = mujoco_jump(xml, delay)
    b = mujoco_jump(xml, delay, refine=2.0)
    record(f"{case}.mujoco_as_written", a)
    record(f"{case}.mujoco_refined_2x", b)
    assert a is not None and b is not None
    assert abs(a["speed_mps"] - b["speed_mps"]) / b["speed_mps"] < 0.01, (a, b)
    assert abs(a["angle_deg"] - b["angle_deg"]) < 1.0, (a, b)


def test_a_target_angle_mjcf_carries_its_solved_hold(tmp_path):
    # `[jump] target_angle_deg` solves the hold that gives the angle (docs/jump.md); the
    # MJCF carries that hold (hip_hold active, its length in the custom numeric
    # hip_hold_s), so MuJoCo run from the file as written, releasing at hip_hold_s,
    # reproduces synth's take-off. Before the file carried it, hip_hold was inactive and
    # MuJoCo fell 0.5-2.2 deg short of the solved angle.
    import mujoco

    text = short_toe(0.0).replace("[jump]\ndelay_s = 0.0\n", "[jump]\ntarget_angle_deg = 65\n")
    out, report = synth_run(text, "short", tmp_path)
    sim = report["jump"]["linkage_massed"]
    assert abs(sim["angle_deg"] - 65.0) < 0.05, sim
    xml = (out / "short.xml").read_text()
    model = mujoco.MjModel.from_xml_string(xml)
    hold = float(model.numeric("hip_hold_s").data[0])
    assert hold == pytest.approx(sim["delay_s"], abs=1e-12) and hold > 0.05, (hold, sim["delay_s"])
    assert model.eq_active0[model.equality("hip_hold").id] == 1
    mj = mujoco_jump(xml, hold)
    compare("short_toe.target_65", sim, mj)
    assert abs(mj["angle_deg"] - 65.0) < 1.0, mj

"""synth's landing (docs/landing.md) against MuJoCo on synth's own MJCF, run as written
from its keyframe `landing` (mj_resetDataKeyframe): the state at first contact.

- The keyframe is a closed pose: the loops' connects are satisfied and the lower contact
  sphere touches the floor.
- From 0.1 m and 0.3 m: MuJoCo's peak ground force between impacts within 5 % of
  synth's `peak_ground_force_n`, its deepest hip angle within 2 deg of `min_hip_deg`, and
  the same verdict on tipping.

A rigid model's touch-down is an impulse; MuJoCo's stiff contact spreads it over a few
steps into a spike of a kilonewton or more. The peak compared is the largest 2 ms average
of the total normal force outside the 3 ms after each touch-down (a contact that begins
after 0.5 ms without one).
"""

import math

import numpy as np
import pytest

from conftest import ROOT, generated_text, record
from test_jump import short_toe, synth_run

WINDOW_S = 2e-3
AFTER_TOUCHDOWN_S = 3e-3


def mujoco_landing(xml, t_end):
    import mujoco

    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("landing").id)
    data.eq_active[model.equality("hip_hold").id] = 0
    mujoco.mj_forward(model, data)
    eq = [i for i in range(data.nefc) if data.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_EQUALITY]
    loop_gap = max(abs(float(data.efc_pos[i])) for i in eq)
    spheres = [model.geom(g).id for g in ("toe_tip", "heel")]
    lowest = min(float(data.geom_xpos[g][2] - model.geom_size[g][0]) for g in spheres)
    floor = model.geom("floor").id
    hip = model.jnt_qposadr[model.joint("hip").id]
    toe = model.body("toe").id
    ts, fz, hips, pitch = [], [], [], []
    force = np.zeros(6)
    while data.time < t_end:
        mujoco.mj_step(model, data)
        f = 0.0
        for i in range(data.ncon):
            c = data.contact[i]
            if floor in (c.geom1, c.geom2):
                mujoco.mj_contactForce(model, data, i, force)
                f += force[0]
        r = data.xmat[toe].reshape(3, 3)
        ts.append(data.time)
        fz.append(f)
        hips.append(math.degrees(data.qpos[hip]))
        pitch.append(math.degrees(math.atan2(r[2, 0], r[0, 0])))
    ts, fz = np.array(ts), np.array(fz)
    dt = model.opt.timestep
    # Touch-downs: a contact force after at least 0.5 ms without one.
    quiet = int(0.5e-3 / dt)
    excluded = np.zeros(len(ts), bool)
    last_on = -10**9
    for k, f in enumerate(fz):
        if f > 0:
            if k - last_on > quiet or k == 0:
                excluded |= (ts >= ts[k] - dt) & (ts <= ts[k] + AFTER_TOUCHDOWN_S)
            last_on = k
    excluded |= ts <= AFTER_TOUCHDOWN_S
    n = int(WINDOW_S / dt)
    avg = np.convolve(fz, np.ones(n) / n, mode="same")
    ok = ~excluded
    for k in np.nonzero(excluded)[0]:
        ok[max(0, k - n // 2) : k + n // 2 + 1] = False
    return {
        "loop_gap_m": loop_gap,
        "lowest_sphere_m": lowest,
        "peak_ground_force_n": float(avg[ok].max()),
        "peak_at_s": float(ts[ok][avg[ok].argmax()]),
        "hips_deg": hips,
        "max_pitch_deg": float(max(pitch, key=abs)),
    }


def design(case):
    """(design.toml text, file stem) of a case."""
    if case in ("rook", "rook-initial"):
        return (ROOT / "templates" / f"{case}.toml").read_text(), case
    if case == "short":
        return short_toe(0.0), "short"
    return generated_text(case), case.replace("-", "_")


@pytest.mark.parametrize("drop_m", [0.1, 0.3])
@pytest.mark.parametrize("case", ["rook", "rook-initial", "short", "gen-a", "gen-b"])
def test_the_landing_is_mujocos(case, drop_m, tmp_path):
    text, name = design(case)
    out, report = synth_run(text + f"\n[landing]\ndrop_height_m = {drop_m}\n", name, tmp_path)
    land = report["landing"]
    t_end = land["peak_at_s"] + 0.03 if land["ending"] == "rebound" else 0.3
    mj = mujoco_landing((out / f"{name}.xml").read_text(), t_end)
    he = report["input"]["postures_deg"]["extended"]["hip"]
    hc = report["input"]["postures_deg"]["crouch"]["hip"]
    toward = 1.0 if hc > he else -1.0
    deepest = max(mj["hips_deg"], key=lambda h: toward * h)
    summary = {k: v for k, v in mj.items() if k != "hips_deg"} | {"deepest_hip_deg": deepest}
    record(f"landing.{case}_{drop_m}.synth", land)
    record(f"landing.{case}_{drop_m}.mujoco", summary)
    assert mj["loop_gap_m"] < 1e-9 and abs(mj["lowest_sphere_m"]) < 1e-9, summary
    assert abs(mj["peak_ground_force_n"] - land["peak_ground_force_n"]) / land["peak_ground_force_n"] < 0.05, (
        land,
        summary,
    )
    assert abs(deepest - land["min_hip_deg"]) < 2.0, (land, summary)
    assert (abs(mj["max_pitch_deg"]) > 30.0) == (land["tips"] != "no"), (land, summary)


def test_a_drop_to_the_crouch_stop_tips_forward_in_both(tmp_path):
    # From 5 m the rook's hip reaches its crouch stop and the robot pitches forward past
    # 30 deg: synth and MuJoCo agree on both.
    text = (ROOT / "templates" / "rook.toml").read_text() + "\n[landing]\ndrop_height_m = 5.0\n"
    out, report = synth_run(text, "rook", tmp_path)
    land = report["landing"]
    mj = mujoco_landing((out / "rook.xml").read_text(), 0.35)
    hc = report["input"]["postures_deg"]["crouch"]["hip"]
    record("landing.rook_5.0.synth", land)
    record("landing.rook_5.0.mujoco", {"max_pitch_deg": mj["max_pitch_deg"], "deepest_hip_deg": max(mj["hips_deg"])})
    assert land["hits_crouch_stop"] and land["tips"] == "forward", land
    assert abs(max(mj["hips_deg"]) - hc) < 0.5 and mj["max_pitch_deg"] < -30.0, mj["max_pitch_deg"]

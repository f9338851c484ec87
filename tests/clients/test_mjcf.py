"""synth's MJCF in MuJoCo, and the URDF with its loops closed from the sidecar in PyBullet:
driven slowly through the stroke, the passive joints must follow synth's own four-bar
solution (report.json `path`); released from the crouch, the leg must jump."""

import json
import math

import numpy as np
import pytest

from conftest import pybullet_index, record

PASSIVE = ["knee", "ankle", "tmt"]


def path_at(report, hip_deg):
    p = report["path"]
    hips = np.array(p["hip_deg"])
    order = np.argsort(hips)
    return {j: float(np.interp(hip_deg, hips[order], np.array(p[f"{j}_deg"])[order])) for j in PASSIVE}


def with_blocks(xml, equality="", actuator=""):
    if equality:
        xml = xml.replace("<equality>", "<equality>\n    " + equality, 1)
    if actuator:
        xml = xml.replace("</mujoco>", f"  <actuator>\n    {actuator}\n  </actuator>\n</mujoco>")
    return xml


def loop_residual(mujoco, model, data):
    worst = 0.0
    for i in range(model.neq):
        if model.eq_type[i] != mujoco.mjtEq.mjEQ_CONNECT:
            continue
        b1, b2 = model.eq_obj1id[i], model.eq_obj2id[i]
        p1 = data.xpos[b1] + data.xmat[b1].reshape(3, 3) @ model.eq_data[i][0:3]
        p2 = data.xpos[b2] + data.xmat[b2].reshape(3, 3) @ model.eq_data[i][3:6]
        worst = max(worst, float(np.linalg.norm(p1 - p2)))
    return worst


def qpos(model, data, joint):
    return data.qpos[model.jnt_qposadr[model.joint(joint).id]]


def test_mjcf_defined_closed_at_the_crouch(outputs):
    import mujoco

    name, out, design, _ = outputs
    model = mujoco.MjModel.from_xml_path(str(out / f"{name}.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for j, v in design["postures"]["crouch"].items():
        assert abs(math.degrees(qpos(model, data, j)) - v) < 1e-9
    assert loop_residual(mujoco, model, data) < 1e-9
    # Three loop closures and the hip hold (inactive unless the design asks for a hold).
    assert sum(model.eq_type[i] == mujoco.mjtEq.mjEQ_CONNECT for i in range(model.neq)) == 3
    assert model.neq == 4 and model.equality("hip_hold").id >= 0


def test_mjcf_driven_hip_moves_the_passive_joints_as_synth_does(outputs):
    import mujoco

    name, out, design, report = outputs
    xml = (out / f"{name}.xml").read_text()
    xml = with_blocks(
        xml,
        equality='<weld name="toe_fixed" body1="toe"/>',
        actuator='<position name="drive" joint="hip" kp="200" kv="2"/>',
    )
    model = mujoco.MjModel.from_xml_string(xml)
    # A kinematic study: gravity, contacts and the hip spring off.
    model.opt.gravity[:] = 0
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    model.jnt_stiffness[:] = 0
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    hc, he = (math.radians(design["postures"][p]["hip"]) for p in ("crouch", "extended"))
    # Through the stroke, 0.5° short of each joint stop (a drive pushing into a stop loads the loops).
    he = he - math.copysign(math.radians(0.5), he - hc)
    T = 3.0
    steps = int(T / model.opt.timestep)
    worst_deg, worst_loop = 0.0, 0.0
    for k in range(steps + 1):
        # A smooth (cosine) profile: no jerk at the start or the end.
        s = min(1.0, k / (0.9 * steps))
        data.ctrl[0] = hc + (he - hc) * 0.5 * (1.0 - math.cos(math.pi * s))
        mujoco.mj_step(model, data)
        if k % 200 == 0:
            hip = math.degrees(qpos(model, data, "hip"))
            want = path_at(report, hip)
            for j in PASSIVE:
                worst_deg = max(worst_deg, abs(math.degrees(qpos(model, data, j)) - want[j]))
            worst_loop = max(worst_loop, loop_residual(mujoco, model, data))
    record(f"{name}.mujoco_drive_worst_deg", worst_deg)
    record(f"{name}.mujoco_drive_loop_m", worst_loop)
    assert abs(math.degrees(qpos(model, data, "hip")) - math.degrees(he)) < 1.0
    assert worst_deg < 0.1, worst_deg
    assert worst_loop < 10e-6, worst_loop


def test_mjcf_welded_toe_speed_follows_the_massed_estimate(outputs):
    """Issue-5 comparison: toe welded, released from the crouch, the body Cg's speed
    against synth's massed linkage estimate at the same hip angle, crouch to stand."""
    import mujoco

    name, out, design, report = outputs
    # The weld as stiff as the loops: a default (soft) weld lets the toe sink 15 mm under the reaction.
    xml = with_blocks((out / f"{name}.xml").read_text(), equality='<weld name="toe_fixed" body1="toe" solref="0.0004 1"/>')
    model = mujoco.MjModel.from_xml_string(xml)
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    body = model.body("body").id
    cg_local = np.array([design["segments"]["hip_cg"] / 1000.0, 0, 0])
    cg = lambda: data.xpos[body] + data.xmat[body].reshape(3, 3) @ cg_local
    p = report["path"]
    hips = np.array(p["hip_deg"])[::-1]
    speeds = np.array([np.nan if v is None else v for v in p["body_speed_massed_mps"]])[::-1]
    stand_hip = design["postures"].get("stand", design["postures"]["extended"])["hip"]
    crouch_hip = design["postures"]["crouch"]["hip"]
    worst, prev = 0.0, cg().copy()
    dt = model.opt.timestep
    for _ in range(int(0.4 / dt)):
        mujoco.mj_step(model, data)
        now = cg().copy()
        v = float(np.linalg.norm(now - prev) / dt)
        prev = now
        hip = math.degrees(qpos(model, data, "hip"))
        if hip <= stand_hip:
            break
        # Compare once the extension is under way (the first 10 % of the stroke the speed is near zero).
        if hip < crouch_hip - 0.1 * (crouch_hip - stand_hip):
            est = float(np.interp(hip, hips, speeds))
            worst = max(worst, abs(v - est) / est)
    record(f"{name}.mujoco_welded_speed_vs_massed_estimate_rel", worst)
    # Issue 5 holds the rook leg (Table 5.3) to 3 %. rook-initial's spring is 11.5 N·m/rad,
    # five times stiffer, and loads MuJoCo's soft loops harder (docs/outputs.md: they dissipate).
    assert worst < (0.03 if name == "rook" else 0.05), worst


def test_mjcf_released_on_the_floor_jumps(outputs):
    # Released at rest from the crouch, the file as written leaves the floor: lift-off as
    # test_jump.py takes it (the start of the first contact-free millisecond; the stiff
    # contacts chatter), with the whole robot's Cg velocity there.
    from test_jump import mujoco_jump

    name, out, design, report = outputs
    mj = mujoco_jump((out / f"{name}.xml").read_text())
    assert mj is not None, "the leg never left the ground"
    result = {
        **mj,
        "estimate_v_plus_mps": report["takeoff"]["linkage_massed"]["v_plus_mps"],
        "estimate_angle_deg": report["takeoff"]["linkage_massed"]["angle_deg"],
    }
    record(f"{name}.mujoco_free_jump", result)
    assert result["speed_mps"] > 0.5


def test_pybullet_loops_from_sidecar_follow_synth(outputs):
    import pybullet as p

    name, out, design, report = outputs
    loops = json.loads((out / f"{name}_loops.json").read_text())
    cid = p.connect(p.DIRECT)
    try:
        p.setGravity(0, 0, 0, physicsClientId=cid)
        rid = p.loadURDF(str(out / f"{name}.urdf"), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
        index = pybullet_index(p, rid, cid)
        path = report["path"]
        for j in ["hip", *PASSIVE]:
            p.resetJointState(rid, index[j], math.radians(path[f"{j}_deg"][0]), physicsClientId=cid)
        for fb, q in zip(["knee", "ankle", "tmt"], path["coupler_joints_deg"]):
            p.resetJointState(rid, index[f"{fb}_coupler_joint"], math.radians(q[0]), physicsClientId=cid)
        # Passive joints: switch off PyBullet's default velocity motors.
        for name_j, i in index.items():
            if not name_j.startswith("link:") and name_j != "hip":
                p.setJointMotorControl2(rid, i, p.VELOCITY_CONTROL, force=0, physicsClientId=cid)
        # Close the loops. PyBullet takes the anchors in each link's centre-of-mass frame,
        # which it turns to the principal axes of the inertia.
        def in_com_frame(link, anchor):
            info = p.getDynamicsInfo(rid, link, physicsClientId=cid)
            inv_pos, inv_orn = p.invertTransform(info[3], info[4])
            return p.multiplyTransforms(inv_pos, inv_orn, anchor, [0, 0, 0, 1])[0]

        for lp in loops["loops"]:
            la, lb = index["link:" + lp["link_a"]], index["link:" + lp["link_b"]]
            pa = in_com_frame(la, lp["anchor_a_m"])
            pb = in_com_frame(lb, lp["anchor_b_m"])
            c = p.createConstraint(rid, la, rid, lb, p.JOINT_POINT2POINT, [0, 0, 0], pa, pb, physicsClientId=cid)
            p.changeConstraint(c, maxForce=1e4, physicsClientId=cid)
        dt = 1e-3
        p.setPhysicsEngineParameter(fixedTimeStep=dt, numSolverIterations=200, physicsClientId=cid)
        hc, he = (math.radians(design["postures"][k]["hip"]) for k in ("crouch", "extended"))
        steps = 3000
        worst = 0.0
        for k in range(steps + 1):
            target = hc + (he - hc) * min(1.0, k / (0.9 * steps))
            p.setJointMotorControl2(rid, index["hip"], p.POSITION_CONTROL, targetPosition=target, force=50, physicsClientId=cid)
            p.stepSimulation(physicsClientId=cid)
            if k % 50 == 0:
                hip = math.degrees(p.getJointState(rid, index["hip"], physicsClientId=cid)[0])
                want = path_at(report, hip)
                for j in PASSIVE:
                    got = math.degrees(p.getJointState(rid, index[j], physicsClientId=cid)[0])
                    worst = max(worst, abs(got - want[j]))
        record(f"{name}.pybullet_loops_worst_deg", worst)
        assert worst < 0.2, worst
    finally:
        p.disconnect(cid)

"""synth's pin loads (docs/loads.md) against MuJoCo's constraint forces on synth's MJCF.

Each four-bar's loop is closed in the MJCF by a `connect` equality at its B pin, named
after the pin (`knee_B`, ...). MuJoCo's force in it (`efc_force` of its three rows, world
frame) is the B pin's force; synth's jump.csv gives the same pin's force from Newton-Euler
along its own take-off (`pin_knee_B_n`, ...). From 1 ms after the release (MuJoCo's soft
loops settle from the rest state over the first steps) to lift-off, MuJoCo's force
averaged over 0.5 ms must lie within 5 % of synth's peak of synth's force at that time.

The average is of the force vector, and its magnitude is compared: near the hip's stop
MuJoCo's loop forces chatter from step to step (on the rook with a 40 mm toe after a 0.1 s
hold, 0.089 s after the release, knee_B's force (x, z) swings between (0.4, -1.3) N and
(-0.7, 2.2) N on consecutive 10 us steps, and a quarter of the step and of the time
constant does not calm it), and the mean of the magnitudes of a force that swings about a
small mean is biased up: 1.6 N there, where synth's passes 0.01 N.
"""

import csv

import numpy as np
import pytest

from conftest import ROOT, generated_text, record
from test_jump import short_toe, synth_run

PINS = ["knee_B", "ankle_B", "tmt_B"]
WINDOW_S = 0.5e-3
SETTLE_S = 1e-3


def mujoco_pin_forces(xml, delay, t_end):
    """[(time from release, [F per pin, world frame])] over MuJoCo's jump as written."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    hold = model.equality("hip_hold").id
    data.eq_active[hold] = 1 if delay > 0 else 0
    ids = [model.equality(p).id for p in PINS]
    out = []
    while data.time < delay + t_end:
        if data.time >= delay - 1e-12:
            data.eq_active[hold] = 0
        mujoco.mj_step(model, data)
        rows = np.arange(data.nefc)
        eq = rows[data.efc_type[: data.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY]
        f = []
        for e in ids:
            r = eq[data.efc_id[eq] == e]
            f.append(np.array(data.efc_force[r], dtype=float))
        out.append((data.time - delay, f))
    return out


CASES = ["rook", "rook-initial", "short-0.1", "gen-a", "gen-b"]


@pytest.mark.parametrize("case", CASES)
def test_pin_forces_agree_with_mujoco(case, tmp_path):
    if case in ("rook", "rook-initial"):
        text, delay = (ROOT / "templates" / f"{case}.toml").read_text(), 0.0
        name = case
    elif case == "short-0.1":
        text, delay, name = short_toe(0.1), 0.1, "short"
    else:
        text, delay, name = generated_text(case), 0.0, case.replace("-", "_")
    out, report = synth_run(text, name, tmp_path)
    jump = report["jump"]["linkage_massed"]
    assert jump["ending"] == "lift-off"
    rows = [r for r in csv.DictReader((out / "jump.csv").open()) if float(r["t_s"]) >= 0.0]
    t = np.array([float(r["t_s"]) for r in rows])
    synth = {p: np.array([float(r[f"pin_{p}_n"]) for r in rows]) for p in PINS}
    liftoff = float(jump["liftoff_s"])
    mj = mujoco_pin_forces((out / f"{name}.xml").read_text(), delay, liftoff)
    mt = np.array([m[0] for m in mj])
    mf = np.array([m[1] for m in mj])  # (step, pin, row)
    worst = {}
    for k, p in enumerate(PINS):
        peak = float(synth[p].max())
        errs = []
        for ts, fs in zip(t, synth[p]):
            if ts < SETTLE_S or ts > liftoff - WINDOW_S:
                continue
            sel = np.abs(mt - ts) <= WINDOW_S / 2
            errs.append(abs(float(np.linalg.norm(mf[sel, k].mean(axis=0))) - fs) / peak)
        worst[p] = max(errs)
        record(f"loads.{case}.{p}", {"synth_peak_n": peak, "worst_diff_of_peak": worst[p]})
    assert all(w < 0.05 for w in worst.values()), worst
    # The report names every pin as the parts sheet does, with its worst case.
    pins = {p["pin"]: p for p in report["loads"]["pins"]}
    assert {"knee B", "ankle B", "tmt B", "hip", "knee", "ankle", "Tmt"} <= set(pins)
    for p in pins.values():
        assert p["peak_n"] > 0 and p["case"] in ("crouch hold", "take-off", "stop impact")

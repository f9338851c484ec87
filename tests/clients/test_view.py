"""view.html in a real browser: Debian's Chromium, headless, driven by Playwright, with the
network off. No console errors; the crouch and extended slider positions draw different
pictures; the hip, knee, ankle and Tmt markers sit where docs/conventions.md puts the joints
for the linkage's joint angles of report.json (an independent construction, conftest's
spec_positions), to 0.5 mm at the drawing's scale; the jump mode plays; the page is
under 2 MB. Screenshots land in target/view/ for a person to look at."""

import math
import pathlib

import pytest

from conftest import ROOT, record, spec_positions

CHROMIUM = "/usr/bin/chromium"
SHOTS = ROOT / "target" / "view"


@pytest.fixture(scope="module")
def browser():
    if not pathlib.Path(CHROMIUM).exists():
        pytest.fail("Debian's chromium is not installed (scripts/setup-clients.sh installs it)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(
            executable_path=CHROMIUM,
            args=["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"],
        )
        yield b
        b.close()


def open_view(browser, out, errors):
    ctx = browser.new_context(viewport={"width": 1400, "height": 900}, offline=True)
    page = ctx.new_page()
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto((out / "view.html").as_uri())
    page.wait_for_function("document.getElementById('marker-hip').hasAttribute('cx')")
    return ctx, page


def set_slider(page, i):
    page.evaluate("i => { const s = document.getElementById('slider'); s.value = i; s.dispatchEvent(new Event('input')); }", i)


def marker_error_mm(page, name, want_m):
    """Distance (mm on the drawing) between marker's centre on screen and where the joint should be."""
    return page.evaluate(
        """([name, x, z]) => {
            const m = document.getElementById('marker-' + name);
            const r = m.getBoundingClientRect();
            const ctm = document.getElementById('world').getScreenCTM();
            const p = document.getElementById('view').createSVGPoint();
            p.x = x; p.y = z;
            const q = p.matrixTransform(ctm);
            const px_per_mm = Math.hypot(ctm.a, ctm.b);
            return Math.hypot(r.x + r.width / 2 - q.x, r.y + r.height / 2 - q.y) / px_per_mm;
        }""",
        [name, want_m[0] * 1000.0, want_m[1] * 1000.0],
    )


def test_view_draws_the_stroke_where_the_joints_are(browser, outputs):
    name, out, design, report = outputs
    size = (out / "view.html").stat().st_size
    assert size < 2_000_000, size
    errors = []
    ctx, page = open_view(browser, out, errors)
    SHOTS.mkdir(parents=True, exist_ok=True)
    path = report["path"]
    n = len(path["hip_deg"])
    shots, worst = [], 0.0
    for i, tag in [(0, "crouch"), (n // 2, "mid"), (n - 1, "extended")]:
        set_slider(page, i)
        posture = {j: path[f"{j}_deg"][i] for j in ["hip", "knee", "ankle", "tmt"]}
        want = spec_positions(design, posture)
        for joint, link in [("hip", "thigh"), ("knee", "shin"), ("ankle", "foot"), ("tmt", "toe")]:
            e = marker_error_mm(page, joint, want[link])
            worst = max(worst, e)
            assert e < 0.5, (tag, joint, e)
        shot = SHOTS / f"{name}_{tag}.png"
        page.screenshot(path=str(shot))
        shots.append(shot.read_bytes())
    assert shots[0] != shots[2], "crouch and extended look the same"
    record(f"{name}.view_marker_worst_mm", worst)
    record(f"{name}.view_bytes", size)
    readout = page.inner_text("#readout")
    assert "joint errors" in readout and "closest pair" in readout, readout
    ctx.close()
    assert not errors, errors


def test_view_plays_the_jump(browser, outputs):
    name, out, design, report = outputs
    errors = []
    ctx, page = open_view(browser, out, errors)
    page.select_option("#mode", "jump")
    n = page.evaluate("D.jump.frames.length")
    assert n > 20
    for i, tag in [(n // 3, "jump_extension"), (n - 1, "jump_liftoff")]:
        set_slider(page, i)
        page.screenshot(path=str(SHOTS / f"{name}_{tag}.png"))
    text = page.inner_text("#readout")
    j = report["jump"]["linkage_massed"]
    assert f"{j['v_mps']:.3f} m/s" in text, text
    assert page.get_attribute("#vel", "visibility") == "visible"
    # Playing runs through to the end on its own.
    page.select_option("#speed", "1")
    page.click("#play")
    page.wait_for_function(f"+document.getElementById('slider').value === {n - 1}", timeout=10_000)
    ctx.close()
    assert not errors, errors


def test_view_flags_what_fails(browser, outputs):
    """A design that breaks a check says so on the page, in the colour for "fails"
    (rook-initial's ankle is 6.68° off its gear model, thesis Table 5.2); a passing one
    says it passes. At the angle of the worst ankle error, that joint's line is flagged."""
    name, out, design, report = outputs
    errors = []
    ctx, page = open_view(browser, out, errors)
    verdict = page.inner_text("#verdict")
    if report["passed"]:
        assert verdict == "passes every check", verdict
    else:
        assert verdict.startswith("FAILS:"), verdict
        colour = page.evaluate("getComputedStyle(document.querySelector('#verdict .fails')).color")
        assert colour == "rgb(192, 0, 192)", colour
        over = [j for j in report["joints"] if abs(j["worst_error_deg"]) > design.get("linkage", {}).get("max_error", 4.0)]
        if over:
            hips = report["path"]["hip_deg"]
            at = min(range(len(hips)), key=lambda i: abs(hips[i] - over[0]["worst_at_hip_deg"]))
            set_slider(page, at)
            flagged = page.evaluate("[...document.querySelectorAll('#readout .fails')].map(e => e.textContent)")
            assert any(over[0]["name"] in t for t in flagged), flagged
    ctx.close()
    assert not errors, errors


def test_view_has_a_scale_bar_joint_labels_and_a_full_legend(browser, outputs):
    """The scale bar is 50 mm long at the drawing's own scale (the world group's screen
    transform, which the marker test above checks against the joints); each joint is
    labelled beside its marker; the gear model's ghost can be hidden; every kind of
    thing drawn has a legend entry."""
    name, out, design, report = outputs
    errors = []
    ctx, page = open_view(browser, out, errors)
    got = page.evaluate(
        """() => {
            const ctm = document.getElementById('world').getScreenCTM();
            const px_per_mm = Math.hypot(ctm.a, ctm.b);
            const r = document.getElementById('scalebar-line').getBoundingClientRect();
            return [r.width / px_per_mm, document.getElementById('scalebar-text').textContent];
        }"""
    )
    assert abs(got[0] - 50.0) < 0.5 and got[1] == "50 mm", got
    for joint in ["hip", "knee", "ankle", "tmt"]:
        d = page.evaluate(
            """n => {
                const a = document.getElementById('label-' + n).getBoundingClientRect();
                const m = document.getElementById('marker-' + n).getBoundingClientRect();
                const ctm = document.getElementById('world').getScreenCTM();
                const px_per_mm = Math.hypot(ctm.a, ctm.b);
                const dx = a.x - (m.x + m.width / 2), dy = (a.y + a.height) - (m.y + m.height / 2);
                return [document.getElementById('label-' + n).textContent, Math.hypot(dx, dy) / px_per_mm,
                        getComputedStyle(document.getElementById('label-' + n)).visibility];
            }""",
            joint,
        )
        assert d[0].lower() == joint and d[1] < 12.0 and d[2] == "visible", (joint, d)
    page.uncheck("#ghost-toggle")
    assert page.get_attribute("#ghost", "visibility") == "hidden"
    page.check("#ghost-toggle")
    keys = set(page.evaluate("[...document.querySelectorAll('#legend li')].map(e => e.dataset.key)"))
    drawn = {"segments", "horns", "couplers", "ghost", "joints", "cg", "body", "span", "contacts", "vel", "scalebar"}
    assert drawn <= keys, drawn - keys
    page.screenshot(path=str(SHOTS / f"{name}_labels.png"))
    ctx.close()
    assert not errors, errors

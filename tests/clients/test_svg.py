"""The drawings: each SVG parses and renders (resvg); parts.svg (the first stock sheet)
is 1:1 in millimetres, with every coupler's hole centres its length apart and no two
parts overlapping."""

import itertools
import math
import xml.etree.ElementTree as ET

from conftest import plate, plate_with, record

NS = {"s": "http://www.w3.org/2000/svg"}
DRAWINGS = ["assembly", "parts", "construction", "error"]


def test_every_drawing_is_millimetre_svg(outputs):
    # Rendering is tested by tests/drawings.rs (resvg); here, the file contract.
    name, out, _, _ = outputs
    for d in DRAWINGS:
        root = ET.parse(out / f"{d}.svg").getroot()
        assert root.get("width").endswith("mm") and root.get("height").endswith("mm")
        vb = [float(x) for x in root.get("viewBox").split()]
        assert vb[2] == float(root.get("width")[:-2]) and vb[3] == float(root.get("height")[:-2])


def sheets_of(out):
    """parts.svg, parts_2.svg, …: the stock sheets in order."""
    extra = sorted(out.glob("parts_*.svg"), key=lambda p: int(p.stem.split("_")[1]))
    return [out / "parts.svg"] + extra


def parts_of(out, sheet=None):
    """Every part of every sheet (or of one sheet file)."""
    if sheet is None:
        merged = {}
        for s in sheets_of(out):
            merged.update(parts_of(out, s))
        return merged
    root = ET.parse(sheet).getroot()
    parts = {}
    for g in root.iter("{http://www.w3.org/2000/svg}g"):
        if g.get("class") == "part":
            holes = [
                (c.get("data-name"), float(c.get("cx")), float(c.get("cy")), float(c.get("r")))
                for c in g.iter("{http://www.w3.org/2000/svg}circle")
                if c.get("class") == "hole"
            ]
            parts[g.get("id")[5:]] = (tuple(float(x) for x in g.get("data-bbox").split()), holes)
    return parts


def test_coupler_holes_are_the_coupler_length_apart(outputs):
    name, out, design, report = outputs
    parts = parts_of(out)
    worst = 0.0
    for fb in report["fourbars"]:
        _, holes = parts[plate(report, f"{fb['name']}_coupler")]
        assert len(holes) == 2
        (_, x1, y1, r1), (_, x2, y2, r2) = holes
        worst = max(worst, abs(math.hypot(x2 - x1, y2 - y1) - fb["c_mm"]))
        # Hole diameter as designed: the pin and the default running fit of 0.1 mm.
        assert abs(2 * r1 - design.get("fabrication", {}).get("pin_diameter", 3.0) - 0.1) < 1e-3
    record(f"{name}.parts_coupler_hole_error_mm", worst)
    assert worst < 0.01, worst


def test_horn_holes_match_the_synthesis(outputs):
    """The horn on each output segment: its pivot hole to its pin hole is b."""
    name, out, _, report = outputs
    parts = parts_of(out)
    seg = {"knee": "shin", "ankle": "foot", "tmt": "toe"}
    pivot = {"knee": "knee", "ankle": "ankle", "tmt": "Tmt"}
    for fb in report["fourbars"]:
        _, holes = parts[plate_with(report, seg[fb["name"]], f"{fb['name']}_out_horn")]
        h = {n: (x, y) for n, x, y, _ in holes}
        d = math.dist(h[pivot[fb["name"]]], h[f"{fb['name']} B"])
        assert abs(d - fb["b_mm"]) < 0.01, (fb["name"], d, fb["b_mm"])


def test_parts_do_not_overlap(outputs):
    _, out, _, report = outputs
    assert len(parts_of(out)) == len(report["stack"]["plates"])
    for sheet in sheets_of(out):
        root = ET.parse(sheet).getroot()
        # Each sheet at its stock size (A4 by default).
        assert (root.get("width"), root.get("height")) == ("297mm", "210mm")
        boxes = [bbox for bbox, _ in parts_of(out, sheet).values()]
        for (ax, ay, aw, ah), (bx, by, bw, bh) in itertools.combinations(boxes, 2):
            apart = ax + aw <= bx or bx + bw <= ax or ay + ah <= by or by + bh <= ay
            assert apart, ((ax, ay, aw, ah), (bx, by, bw, bh))

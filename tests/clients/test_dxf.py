"""The cutter's files in ezdxf (and shapely for the geometry), on both templates and the
two generated designs: every DXF reads and audits clean; on the sheets, every part is one
valid polygon with its holes, inside the sheet and apart from the others; the holes are
where the linkage puts them (centre-to-centre distances equal the report's link lengths
and the design's segment lengths to 1e-3 mm); kerf and fit move outlines and holes by the
stated amounts."""

import itertools
import json
import math
import subprocess

import pytest

from conftest import ROOT, plate_holes, plates, record, synth_binary

# The rigid bodies cut from plate; a body may be laminated from plates in several layers
# (conftest.plates), each with its holes (conftest.plate_holes).
BODIES = ["body_bracket", "thigh", "shin", "foot", "toe", "knee_coupler", "ankle_coupler", "tmt_coupler"]


def all_plates(report):
    return [name for body in BODIES for name in plates(report, body)]


def read(path):
    import ezdxf

    doc = ezdxf.readfile(str(path))
    auditor = doc.audit()
    assert not auditor.errors and not auditor.fixes, [f.message for f in auditor.errors + auditor.fixes]
    assert doc.header["$INSUNITS"] == 4, "millimetres"
    return doc


def entities(doc, kind, layer):
    return [e for e in doc.modelspace() if e.dxftype() == kind and e.dxf.layer == layer]


def polygons(doc, layer):
    """Each closed LWPOLYLINE of a layer as a shapely polygon, its arcs flattened to 1 um."""
    from ezdxf import path
    from shapely.geometry import Polygon

    out = []
    for e in entities(doc, "LWPOLYLINE", layer):
        assert e.closed
        out.append(Polygon(ring_points(e)))
    return out


def ring_points(e):
    """A closed LWPOLYLINE's points, its arcs flattened to 1 um, without the repeated
    closing point (the flattened last arc ends on the first vertex to rounding, which
    shapely would read as a spike)."""
    import math

    from ezdxf import path

    pts = [(v.x, v.y) for v in path.make_path(e).flattening(0.001)]
    pts = [p for i, p in enumerate(pts) if i == 0 or math.dist(p, pts[i - 1]) > 1e-9]
    if len(pts) > 1 and math.dist(pts[0], pts[-1]) < 1e-9:
        pts = pts[:-1]
    return pts


def circles(doc):
    return [(e.dxf.center.x, e.dxf.center.y, e.dxf.radius) for e in entities(doc, "CIRCLE", "CUT")]


def parts_with_holes(doc):
    """[(outline polygon, [hole circles inside it])]."""
    from shapely.geometry import Point

    outs = polygons(doc, "CUT")
    holes = circles(doc)
    result = []
    for poly in outs:
        mine = [h for h in holes if poly.contains(Point(h[0], h[1]))]
        result.append((poly, mine))
    assert sum(len(m) for _, m in result) == len(holes), "every hole in one part"
    return result


def test_every_dxf_reads_clean_and_the_sheet_parts_are_cut_ready(sim_outputs):
    from shapely.geometry import Point, Polygon

    name, out, design, report = sim_outputs
    files = sorted(out.glob("*.dxf"))
    assert {f.name for f in files} == {"parts_a4.dxf"} | {f"part_{p}.dxf" for p in all_plates(report)}
    for f in files:
        read(f)
    doc = read(out / "parts_a4.dxf")
    sheets = polygons(doc, "SHEET")
    assert all(abs(s.area - 297 * 210) < 1e-6 for s in sheets)
    parts = parts_with_holes(doc)
    assert len(parts) == len(all_plates(report))
    for poly, holes in parts:
        # One valid polygon with its holes cut out: as many interiors as holes.
        cut = poly
        for x, y, r in holes:
            cut = cut.difference(Point(x, y).buffer(r, quad_segs=64))
        assert cut.geom_type == "Polygon" and cut.is_valid and len(cut.interiors) == len(holes)
        assert any(s.contains(poly) for s in sheets), "inside a sheet"
    for (a, _), (b, _) in itertools.combinations(parts, 2):
        assert not a.intersects(b), "parts overlap"
    # Hole counts per plate, from the single-part files.
    for name in all_plates(report):
        n = plate_holes(report, name)
        single = parts_with_holes(read(out / f"part_{name}.dxf"))
        assert len(single) == 1 and len(single[0][1]) == n, (name, n, len(single[0][1]))
    record(f"{name}.dxf_sheets", len(sheets))


def distances(out, report, body):
    """Centre-to-centre distances of the holes of every plate of a body."""
    got = []
    for name in plates(report, body):
        ((_, holes),) = parts_with_holes(read(out / f"part_{name}.dxf"))
        got += [math.dist(a[:2], b[:2]) for a, b in itertools.combinations(holes, 2)]
    return got


def test_hole_centres_are_where_the_linkage_puts_them(sim_outputs):
    name, out, design, report = sim_outputs
    seg = design["segments"]
    fb = {f["name"]: f for f in report["fourbars"]}
    # Each part's pairs of holes that the design fixes: segment lengths and link lengths.
    expect = {
        "thigh": [seg["thigh"], fb["ankle"]["a_mm"]],
        "shin": [seg["shin"], fb["knee"]["b_mm"], fb["tmt"]["a_mm"]],
        "foot": [seg["foot"], fb["ankle"]["b_mm"]],
        "toe": [fb["tmt"]["b_mm"]],
        "body_bracket": [fb["knee"]["a_mm"]],
        "knee_coupler": [fb["knee"]["c_mm"]],
        "ankle_coupler": [fb["ankle"]["c_mm"]],
        "tmt_coupler": [fb["tmt"]["c_mm"]],
    }
    worst = 0.0
    for part, lengths in expect.items():
        got = distances(out, report, part)
        for length in lengths:
            err = min(abs(g - length) for g in got)
            worst = max(worst, err)
            assert err < 1e-3, (part, length, got)
    record(f"{name}.dxf_hole_distance_worst_mm", worst)


def test_kerf_and_fit_change_outlines_and_holes_by_the_stated_amounts(tmp_path):
    from shapely.geometry import Point

    base = (ROOT / "templates" / "rook.toml").read_text()
    runs = {}
    for label, extra in [("nominal", ""), ("cut", "kerf = 0.2\npin_fit = 0.3\n")]:
        text = base.replace("density = 1600", "density = 1600\n" + extra)
        (tmp_path / f"{label}.toml").write_text(text)
        out = tmp_path / label
        proc = subprocess.run([str(synth_binary()), str(tmp_path / f"{label}.toml"), "--out", str(out), "--quiet"], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        runs[label] = out
    reports = {k: json.loads((v / "report.json").read_text()) for k, v in runs.items()}
    assert all_plates(reports["nominal"]) == all_plates(reports["cut"])
    for part in all_plates(reports["nominal"]):
        ((a, ha),) = parts_with_holes(read(runs["nominal"] / f"part_{part}.dxf"))
        ((b, hb),) = parts_with_holes(read(runs["cut"] / f"part_{part}.dxf"))
        # Holes: pin 3 + default fit 0.1 as designed; 3 + 0.3 - 0.2 with kerf and fit.
        assert all(abs(2 * r - 3.1) < 1e-9 for _, _, r in ha)
        assert all(abs(2 * r - 3.1) < 1e-9 for _, _, r in hb)
        # The contour: half the kerf outside, everywhere.
        assert a.buffer(0.1, quad_segs=64).symmetric_difference(b).area < 1e-3 * b.length
        # Every point of the cut contour half the kerf from the designed one (an outward
        # offset; the designed contour's sharp re-entrant corners move by more, as an
        # offset's do).
        ring = b.exterior
        worst = max(abs(a.exterior.distance(ring.interpolate(t, normalized=True)) - 0.1) for t in [k / 2000 for k in range(2000)])
        assert worst < 2e-3, (part, worst)


def test_the_cut_files_follow_shop_conventions(sim_outputs):
    """What a laser cutter and a shop expect (read with ezdxf, checked with shapely): CUT
    holds only the closed contours and the holes; SHEET and NOTES do not plot; every part's
    name is engraved inside its own contour, clear of its holes; Ø and ° are written as
    %%c and %%d; $MEASUREMENT is metric and the extents are the drawing's."""
    from ezdxf import path
    from shapely.geometry import Point, Polygon, box
    from shapely.affinity import rotate

    name, out, design, report = sim_outputs
    for f in sorted(out.glob("*.dxf")):
        doc = read(f)
        assert doc.header["$MEASUREMENT"] == 1, f.name
        lo, hi = doc.header["$EXTMIN"], doc.header["$EXTMAX"]
        assert hi[0] > lo[0] and hi[1] > lo[1], (f.name, lo, hi)
        layers = {l.dxf.name: l for l in doc.layers}
        assert layers["CUT"].dxf.color == 1 and layers["ENGRAVE"].dxf.color == 5
        for nonplot in ("SHEET", "NOTES"):
            assert nonplot in layers and not layers[nonplot].dxf.plot, (f.name, nonplot)
        for plotted in ("CUT", "ENGRAVE"):
            assert layers[plotted].dxf.plot, (f.name, plotted)
        cut = [e for e in doc.modelspace() if e.dxf.layer == "CUT"]
        assert cut and all(e.dxftype() in ("LWPOLYLINE", "CIRCLE") for e in cut), f.name
        assert all(e.closed for e in cut if e.dxftype() == "LWPOLYLINE"), f.name
        for e in doc.modelspace().query("TEXT"):
            t = e.dxf.text
            assert "Ø" not in t and "°" not in t and "\\U+" not in t, t
    doc = read(out / "parts_a4.dxf")
    outlines = [Polygon(ring_points(e)) for e in entities(doc, "LWPOLYLINE", "CUT")]
    holes = circles(doc)
    names = [e for e in doc.modelspace().query("TEXT") if e.dxf.layer == "ENGRAVE"]
    assert sorted(e.dxf.text for e in names) == sorted(all_plates(report)), [e.dxf.text for e in names]
    worst = math.inf
    for e in names:
        h = e.dxf.height
        assert h >= 1.5, (e.dxf.text, h)
        # The text's box (its advance at most 0.62 of its height a character), turned.
        x, y = e.dxf.insert.x, e.dxf.insert.y
        w = 0.62 * h * len(e.dxf.text)
        rect = rotate(box(x, y, x + w, y + h), e.dxf.rotation, origin=(x, y))
        own = [o for o in outlines if o.contains(rect.centroid)]
        assert len(own) == 1 and own[0].contains(rect), e.dxf.text
        for cx, cy, r in holes:
            if own[0].contains(Point(cx, cy)):
                worst = min(worst, rect.distance(Point(cx, cy)) - r)
    assert worst > 0.4, worst
    record(f"{name}_dxf_engraving_least_hole_clearance_mm", worst)

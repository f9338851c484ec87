//! The cutter's files, written with the dxf crate (AutoCAD 2000 DXF, millimetres):
//! `parts_<sheet>.dxf` with every sheet side by side, and `part_<name>.dxf` for each
//! part alone. Layers: `CUT` (each part's one closed contour, a lightweight polyline
//! with its arcs as bulges, and its holes as circles; red), `ENGRAVE` (each part's name
//! inside its own contour, an orientation mark where its holes are not in one line, and
//! the Cg and toe-tip marks; blue), `NOTES` (dimensions, hole names and the title block,
//! beside the parts) and `SHEET` (the sheets' edges): the last two do not plot.
//!
//! The dxf crate writes the symbol tables' head records without a handle; they are given
//! one (above every handle in the file, `$HANDSEED` moved past them) so that readers that
//! audit the file find nothing to repair. Its dates and fingerprint are fixed, so that two
//! runs give the same bytes.
//!
//! Entry points: [`sheets_dxf`], [`part_dxf`].

use super::ExportError;
use super::cut::{
    Engraving, FOOTER_MM, Fabrication, Label, SHEET_MARGIN_MM, TEXT_MM, placed_outline, placed_point,
};
use cavalier_contours::polyline::{PlineSource, Polyline};
use dxf::entities::{Circle, Entity, EntityType, Line, LwPolyline, Text};
use dxf::enums::{AcadVersion, Units};
use dxf::tables::Layer;
use dxf::{Color, Drawing, LwPolylineVertex, Point};
use nalgebra::Vector2;

/// Space between two sheets in `parts_<sheet>.dxf`, mm.
pub const SHEET_SPACING_MM: f64 = 20.0;

fn drawing() -> Drawing {
    let mut d = Drawing::new();
    d.header.version = AcadVersion::R2000;
    d.header.default_drawing_units = Units::Millimeters;
    d.header.drawing_units = dxf::enums::DrawingUnits::Metric;
    // CUT red and ENGRAVE blue, as the parts sheet draws them; NOTES (labels off the
    // parts, the title block) and SHEET (the sheets' edges) do not plot.
    for (name, color, plotted) in
        [("CUT", 1, true), ("ENGRAVE", 5, true), ("NOTES", 8, false), ("SHEET", 8, false)]
    {
        d.add_layer(Layer {
            name: name.into(),
            color: Color::from_index(color),
            is_layer_plotted: plotted,
            ..Default::default()
        });
    }
    d
}

/// Text as every DXF reader reads it: Ø and ° as the `%%c` and `%%d` codes, and the
/// few other non-ASCII characters synth writes spelled in ASCII (a reader shows `\U+`
/// escapes literally).
fn dxf_text(t: &str) -> String {
    t.replace('Ø', "%%c")
        .replace('°', "%%d")
        .replace('³', "3")
        .replace('²', "2")
        .replace(['×'], "x")
        .replace(['−', '–'], "-")
}

/// The drawing's extents ($EXTMIN, $EXTMAX), from every point written.
fn set_extents(d: &mut Drawing, lo: Vector2<f64>, hi: Vector2<f64>) {
    d.header.minimum_drawing_extents = Point::new(lo.x, lo.y, 0.0);
    d.header.maximum_drawing_extents = Point::new(hi.x, hi.y, 0.0);
}

/// A part's name (and orientation mark) on ENGRAVE, turned and moved onto its sheet.
fn engrave(
    d: &mut Drawing,
    e: &Engraving,
    place: &dyn Fn(Vector2<f64>) -> Vector2<f64>,
    at: Vector2<f64>,
    angle_rad: f64,
) {
    d.add_entity(on(
        "ENGRAVE",
        EntityType::Text(Text {
            location: Point::new(at.x, at.y, 0.0),
            text_height: e.height_mm,
            value: dxf_text(&e.text),
            rotation: angle_rad.to_degrees(),
            ..Default::default()
        }),
    ));
    if let Some(m) = e.mark {
        let mut pl = LwPolyline::default();
        pl.set_is_closed(true);
        for q in m.map(place) {
            pl.vertices.push(LwPolylineVertex { x: q.x, y: q.y, ..Default::default() });
        }
        d.add_entity(on("ENGRAVE", EntityType::LwPolyline(pl)));
    }
}

fn on(layer: &str, e: EntityType) -> Entity {
    let mut e = Entity::new(e);
    e.common.layer = layer.into();
    e
}

fn polyline(p: &Polyline<f64>, off: Vector2<f64>) -> EntityType {
    let mut pl = LwPolyline::default();
    pl.set_is_closed(true);
    for v in p.iter_vertexes() {
        pl.vertices.push(LwPolylineVertex {
            x: v.x + off.x,
            y: v.y + off.y,
            bulge: v.bulge,
            ..Default::default()
        });
    }
    EntityType::LwPolyline(pl)
}

fn text(l: &Label, off: Vector2<f64>) -> EntityType {
    EntityType::Text(Text {
        location: Point::new(l.at_mm.x + off.x, l.at_mm.y + off.y, 0.0),
        text_height: l.height_mm,
        value: dxf_text(&l.text),
        ..Default::default()
    })
}

fn cross(d: &mut Drawing, c: Vector2<f64>, r: f64) {
    for (a, b) in [((c.x - r, c.y), (c.x + r, c.y)), ((c.x, c.y - r), (c.x, c.y + r))] {
        d.add_entity(on(
            "ENGRAVE",
            EntityType::Line(Line::new(Point::new(a.0, a.1, 0.0), Point::new(b.0, b.1, 0.0))),
        ));
    }
}

/// Gives the symbol tables' head records a handle each and fixes the header's dates and
/// GUIDs (see the module doc).
fn tidy(text: &str) -> String {
    use std::borrow::Cow;
    let lines: Vec<&str> = text.lines().collect();
    let mut max = 0u64;
    for pair in lines.chunks(2) {
        if let [code, value] = pair
            && matches!(code.trim(), "5" | "105")
            && let Ok(h) = u64::from_str_radix(value.trim(), 16)
        {
            max = max.max(h);
        }
    }
    // The lines borrowed from `text` but for the few made here.
    let mut out: Vec<Cow<str>> = Vec::with_capacity(lines.len() + 64);
    let mut next = max + 1;
    let mut i = 0;
    while i + 1 < lines.len() {
        let (code, value) = (lines[i], lines[i + 1]);
        out.push(code.into());
        out.push(value.into());
        // "0 TABLE" then "2 NAME": the head's handle and owner go after the name.
        if code.trim() == "0"
            && value.trim() == "TABLE"
            && i + 4 < lines.len()
            && lines[i + 2].trim() == "2"
            && lines[i + 4].trim() != "5"
        {
            out.push(lines[i + 2].into());
            out.push(lines[i + 3].into());
            out.push("  5".into());
            out.push(format!("{next:X}").into());
            out.push("330".into());
            out.push("0".into());
            next += 1;
            i += 4;
            continue;
        }
        i += 2;
    }
    if i < lines.len() {
        out.push(lines[i].into());
    }
    // Header values that would differ between runs: the dates (fixed at 2000-01-01, as a
    // Julian day) and the GUIDs (fixed), so that a design gives the same bytes.
    for k in 0..out.len().saturating_sub(2) {
        let fixed = match out[k].trim() {
            "$TDCREATE" | "$TDUCREATE" | "$TDUPDATE" | "$TDUUPDATE" => Some("2451544.5"),
            "$FINGERPRINTGUID" => Some("5ce7d0a1-0000-4000-8000-000000000000"),
            "$VERSIONGUID" => Some("5ce7d0a1-0000-4000-8000-000000000001"),
            _ => None,
        };
        if let Some(v) = fixed {
            out[k + 2] = v.into();
        }
    }
    // $HANDSEED past every handle: the value two lines after the first line that ends
    // in it.
    if let Some(k) = out.iter().position(|l| l.ends_with("$HANDSEED"))
        && k + 2 < out.len()
    {
        out[k + 2] = format!("{next:X}").into();
    }
    let mut text = String::with_capacity(text.len() + 256);
    for l in &out {
        text.push_str(l);
        text.push_str("\r\n");
    }
    text
}

fn save(d: &Drawing) -> Result<String, ExportError> {
    let mut buf = Vec::new();
    d.save(&mut buf).map_err(|e| ExportError::Writer(e.to_string()))?;
    let text = String::from_utf8(buf).map_err(|e| ExportError::Writer(e.to_string()))?;
    Ok(tidy(&text))
}

/// `parts_<sheet>.dxf`: every sheet, side by side along x.
pub fn sheets_dxf(f: &Fabrication) -> Result<String, ExportError> {
    let mut d = drawing();
    let mut x0 = 0.0;
    for sheet in &f.sheets {
        let (sw, sh) = sheet.size_mm;
        let off = Vector2::new(x0, 0.0);
        x0 += sw + SHEET_SPACING_MM;
        let mut edge = LwPolyline::default();
        edge.set_is_closed(true);
        for (x, y) in [(0.0, 0.0), (sw, 0.0), (sw, sh), (0.0, sh)] {
            edge.vertices.push(LwPolylineVertex { x: x + off.x, y: y + off.y, ..Default::default() });
        }
        d.add_entity(on("SHEET", EntityType::LwPolyline(edge)));
        for pl in &sheet.placed {
            let p = &f.parts[pl.part];
            d.add_entity(on("CUT", polyline(&placed_outline(f, pl), off)));
            for h in &p.holes {
                let c = placed_point(pl, h.centre_mm) + off;
                d.add_entity(on(
                    "CUT",
                    EntityType::Circle(Circle::new(Point::new(c.x, c.y, 0.0), h.diameter_mm / 2.0)),
                ));
            }
            for (_, m) in &p.marks {
                cross(&mut d, placed_point(pl, *m) + off, 1.5);
            }
            if let Some(e) = &p.engraving {
                let (at, angle) = super::cut::engraving_on_sheet(e, pl);
                engrave(&mut d, e, &|q| placed_point(pl, q) + off, at + off, angle);
            }
        }
        for l in &sheet.labels {
            d.add_entity(on("NOTES", text(l, off)));
        }
        for (i, line) in f.title.iter().enumerate() {
            let l = Label {
                text: line.clone(),
                at_mm: Vector2::new(SHEET_MARGIN_MM, FOOTER_MM - 2.0 - TEXT_MM - i as f64 * 3.4),
                height_mm: TEXT_MM,
            };
            d.add_entity(on("NOTES", text(&l, off)));
        }
    }
    let w = f.sheets.iter().map(|s| s.size_mm.0).sum::<f64>()
        + SHEET_SPACING_MM * (f.sheets.len().max(1) - 1) as f64;
    let h = f.sheets.iter().map(|s| s.size_mm.1).fold(0.0, f64::max);
    set_extents(&mut d, Vector2::zeros(), Vector2::new(w, h));
    save(&d)
}

/// `part_<name>.dxf`: one part in its own frame.
pub fn part_dxf(f: &Fabrication, index: usize) -> Result<String, ExportError> {
    let mut d = drawing();
    let p = &f.parts[index];
    d.add_entity(on("CUT", polyline(&p.outline, Vector2::zeros())));
    for h in &p.holes {
        let c = h.centre_mm;
        d.add_entity(on(
            "CUT",
            EntityType::Circle(Circle::new(Point::new(c.x, c.y, 0.0), h.diameter_mm / 2.0)),
        ));
    }
    for (_, m) in &p.marks {
        cross(&mut d, *m, 1.5);
    }
    let pts = super::cut::polygon(&p.outline, 0.1);
    let lo = pts.iter().fold(Vector2::new(f64::INFINITY, f64::INFINITY), |a, q| a.inf(q));
    let hi = pts.iter().fold(Vector2::new(f64::NEG_INFINITY, f64::NEG_INFINITY), |a, q| a.sup(q));
    match &p.engraving {
        Some(e) => engrave(&mut d, e, &|q| q, e.at_mm, e.angle_rad),
        None => {
            let name =
                Label { text: p.name.clone(), at_mm: Vector2::new(lo.x, lo.y - 5.0), height_mm: TEXT_MM };
            d.add_entity(on("NOTES", text(&name, Vector2::zeros())));
        }
    }
    for (i, line) in f.title.iter().enumerate() {
        let l = Label {
            text: line.clone(),
            at_mm: Vector2::new(lo.x, lo.y - 9.0 - 3.6 * i as f64),
            height_mm: TEXT_MM,
        };
        d.add_entity(on("NOTES", text(&l, Vector2::zeros())));
    }
    set_extents(&mut d, lo, hi);
    save(&d)
}

//! The cutter's files, written with the dxf crate (AutoCAD 2000 DXF, millimetres):
//! `parts_<sheet>.dxf` with every sheet side by side, and `part_<name>.dxf` for each
//! part alone. Layers: `CUT` (each part's one closed contour, a lightweight polyline
//! with its arcs as bulges, and its holes as circles), `ENGRAVE` (names, dimensions and
//! marks), `SHEET` (the sheets' edges; neither cut nor engraved).
//!
//! The dxf crate writes the symbol tables' head records without a handle; they are given
//! one (above every handle in the file, `$HANDSEED` moved past them) so that readers that
//! audit the file find nothing to repair. Its dates and fingerprint are fixed, so that two
//! runs give the same bytes.
//!
//! Entry points: [`sheets_dxf`], [`part_dxf`].

use super::ExportError;
use super::cut::{Fabrication, Label, placed_outline, placed_point};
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
    for (name, color) in [("CUT", 1), ("ENGRAVE", 5), ("SHEET", 8)] {
        d.add_layer(Layer { name: name.into(), color: Color::from_index(color), ..Default::default() });
    }
    d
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
        value: l.text.clone(),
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
    let mut out = Vec::with_capacity(lines.len() + 64);
    let mut next = max + 1;
    let mut i = 0;
    while i + 1 < lines.len() {
        let (code, value) = (lines[i], lines[i + 1]);
        out.push(code.to_string());
        out.push(value.to_string());
        // "0 TABLE" then "2 NAME": the head's handle and owner go after the name.
        if code.trim() == "0"
            && value.trim() == "TABLE"
            && i + 4 < lines.len()
            && lines[i + 2].trim() == "2"
            && lines[i + 4].trim() != "5"
        {
            out.push(lines[i + 2].to_string());
            out.push(lines[i + 3].to_string());
            out.push("  5".into());
            out.push(format!("{next:X}"));
            out.push("330".into());
            out.push("0".into());
            next += 1;
            i += 4;
            continue;
        }
        i += 2;
    }
    if i < lines.len() {
        out.push(lines[i].to_string());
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
            out[k + 2] = v.to_string();
        }
    }
    // $HANDSEED past every handle.
    let mut text = out.join("\r\n");
    if let Some(at) = text.find("$HANDSEED") {
        let rest = &text[at..];
        let mut it = rest.splitn(4, "\r\n");
        let (_, code, seed) = (it.next(), it.next(), it.next());
        if let (Some(code), Some(seed)) = (code, seed) {
            let old = format!("$HANDSEED\r\n{code}\r\n{seed}");
            text = text.replacen(&old, &format!("$HANDSEED\r\n{code}\r\n{next:X}"), 1);
        }
    }
    text + "\r\n"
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
        }
        for l in &sheet.labels {
            d.add_entity(on("ENGRAVE", text(l, off)));
        }
    }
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
    let lo = super::cut::polygon(&p.outline, 0.1)
        .iter()
        .fold(Vector2::new(f64::INFINITY, f64::INFINITY), |a, q| a.inf(q));
    let name = Label { text: p.name.clone(), at_mm: Vector2::new(lo.x, lo.y - 5.0), height_mm: 2.5 };
    d.add_entity(on("ENGRAVE", text(&name, Vector2::zeros())));
    save(&d)
}

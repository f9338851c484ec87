//! `stack.svg`: the plate stack in section along every pin, at [`SCALE`]:1.
//!
//! One row per pin or fixing, the layers in columns (the lowest on the left), so that
//! the rows together are the leg exploded across its plane: each row draws the pin with
//! its e-clips, the plates it passes through (named by their body), the washers between
//! them and the spacers in the layers it crosses without a plate, and says its length
//! and order. The header names every layer's plates; the title block gives the stack's
//! thickness and the parts list (bom.csv) it goes with.
//!
//! Entry point: [`stack_svg`].

use crate::bom::{RETENTION_MM, grip_mm};
use crate::pipeline::Analysis;
use crate::plot::{r as f, text};
use crate::stack::layer_label;
use svg::Document;
use svg::node::element::{Rectangle, Text};

/// Drawing scale: the section is drawn this many times full size.
pub const SCALE: f64 = 3.0;
/// Text height, mm (ISO 3098's least).
const TEXT: f64 = 2.5;
/// Page width, mm (A4 landscape).
const PAGE_W: f64 = 297.0;
/// Margin, mm.
const MARGIN: f64 = 10.0;

fn rect(x: f64, y: f64, w: f64, h: f64, fill: &str, stroke: &str) -> Rectangle {
    Rectangle::new()
        .set("x", f(x))
        .set("y", f(y))
        .set("width", f(w))
        .set("height", f(h))
        .set("fill", fill)
        .set("stroke", stroke)
        .set("stroke-width", 0.25)
}

fn vertical(x: f64, y: f64, s: &str) -> Text {
    text(x, y, TEXT, s).set("transform", format!("rotate(-90 {} {})", f(x), f(y)))
}

/// `stack.svg` of an analysis.
pub fn stack_svg(an: &Analysis) -> String {
    let d = &an.design;
    let fab = &d.fabrication;
    let stack = &an.stack;
    let (t, gap, w, pin) =
        (fab.thickness_m * 1e3, fab.layer_gap_m * 1e3, fab.link_width_m * 1e3, fab.pin_diameter_m * 1e3);
    let (lo, hi) = stack.range();
    let pitch = (t + gap) * SCALE;
    let label_w = 34.0;
    let x0 = MARGIN + label_w + RETENTION_MM * SCALE + 2.0;
    let layer_x = |l: i64| x0 + (l - lo) as f64 * pitch;
    let row_h = w * SCALE + 6.0;
    // The header: one column per layer, its plates listed under its label.
    let per_layer: Vec<Vec<&str>> = (lo..=hi)
        .map(|l| stack.plates.iter().filter(|p| p.layer == l).map(|p| p.name.as_str()).collect())
        .collect();
    let header_lines = per_layer.iter().map(Vec::len).max().unwrap_or(0);
    let header_h = 16.0 + 4.0 * (header_lines as f64 + 1.0);
    let notes_x = layer_x(hi) + t * SCALE + RETENTION_MM * SCALE + 6.0;
    let h = header_h + row_h * stack.pins.len() as f64 + 30.0;
    let mut doc = Document::new()
        .set("width", format!("{}mm", f(PAGE_W)))
        .set("height", format!("{}mm", f(h)))
        .set("viewBox", (0, 0, f(PAGE_W), f(h)))
        .add(Rectangle::new().set("width", "100%").set("height", "100%").set("fill", "white"));
    doc = doc.add(text(
        MARGIN,
        MARGIN + 2.0,
        4.0,
        format!("{}: the plate stack, sections along each pin at {SCALE}:1", d.name),
    ));
    // Layer columns: their labels and plates, laid out as a table beside the sections.
    let table_y = MARGIN + 9.0;
    doc = doc.add(text(MARGIN, table_y, TEXT, "layer"));
    let col_w = ((PAGE_W - 2.0 * MARGIN - label_w) / per_layer.len().max(1) as f64).min(45.0);
    for (k, names) in per_layer.iter().enumerate() {
        let x = MARGIN + label_w + col_w * k as f64;
        doc = doc.add(text(x, table_y, TEXT, layer_label(lo + k as i64)));
        for (j, n) in names.iter().enumerate() {
            doc = doc.add(text(x, table_y + 4.0 * (j as f64 + 1.0), TEXT, *n));
        }
    }
    let mut y = header_h;
    for pin_row in &stack.pins {
        let (plo, phi) = pin_row.span(stack);
        let grip = grip_mm(d, plo, phi);
        let mid = y + row_h / 2.0;
        let length = grip + 2.0 * RETENTION_MM;
        let kind = if pin_row.turning {
            "pin"
        } else if pin_row.name.starts_with("body fix") {
            "screw"
        } else {
            "rivet"
        };
        doc = doc.add(text(MARGIN, mid - 1.0, TEXT, format!("{kind} {}", pin_row.name)));
        let size = if pin_row.turning || kind == "rivet" {
            format!("Ø{pin:.1} × {length:.1} mm")
        } else {
            format!("Ø{pin:.1}, grip {grip:.1} mm")
        };
        doc = doc.add(text(MARGIN, mid + 3.0, TEXT, size));
        // The pin (drawn first, the plates over it), its clips at the grip's ends.
        let (px0, px1) =
            (layer_x(plo) - RETENTION_MM * SCALE, layer_x(phi) + t * SCALE + RETENTION_MM * SCALE);
        doc = doc.add(rect(px0, mid - pin * SCALE / 2.0, px1 - px0, pin * SCALE, "#d9d9d9", "#555555"));
        if pin_row.turning {
            for x in [layer_x(plo) - 0.6 * SCALE, layer_x(phi) + t * SCALE] {
                doc = doc.add(rect(
                    x,
                    mid - pin * SCALE * 0.8,
                    0.6 * SCALE,
                    pin * SCALE * 1.6,
                    "#333333",
                    "#333333",
                ));
            }
        }
        for &k in &pin_row.plates {
            let p = &stack.plates[k];
            let x = layer_x(p.layer);
            doc = doc.add(
                rect(x, mid - w * SCALE / 2.0, t * SCALE, w * SCALE, "#fbe3c0", "#000000")
                    .set("class", "plate")
                    .set("data-plate", p.name.clone()),
            );
            doc = doc.add(vertical(
                x + t * SCALE / 2.0 + TEXT * 0.35,
                mid + w * SCALE / 2.0 - 1.0,
                p.rigid.segment_name(),
            ));
        }
        for &g in &pin_row.spacers {
            let x = layer_x(g);
            doc = doc.add(
                rect(x, mid - w * SCALE / 2.0 * 0.8, t * SCALE, w * SCALE * 0.8, "#c6dbef", "#08519c")
                    .set("class", "spacer"),
            );
            doc = doc.add(vertical(x + t * SCALE / 2.0 + TEXT * 0.35, mid + w * SCALE * 0.4 - 1.0, "spacer"));
        }
        for l in plo..phi {
            let x = layer_x(l) + t * SCALE;
            doc = doc.add(
                rect(x, mid - w * SCALE / 2.0 * 0.9, gap * SCALE, w * SCALE * 0.9, "#9e9e9e", "#555555")
                    .set("class", "washer"),
            );
        }
        let order: Vec<&str> = pin_row.plates.iter().map(|&k| stack.plates[k].name.as_str()).collect();
        doc = doc.add(text(notes_x, mid - 1.0, TEXT, order.join(" · ")));
        let extra = match (phi - plo, pin_row.spacers.len()) {
            (0, _) => "one plate".to_string(),
            (n, 0) => format!("{n} washer{} {gap:.2} mm", if n == 1 { "" } else { "s" }),
            (n, s) => {
                format!("{n} washers {gap:.2} mm, {s} spacer{} {t:.2} mm", if s == 1 { "" } else { "s" })
            }
        };
        doc = doc.add(text(notes_x, mid + 3.0, TEXT, extra));
        y += row_h;
    }
    let thick = stack.thickness_m(fab.thickness_m, fab.layer_gap_m) * 1e3;
    let foot = format!(
        "{} layers, {thick:.2} mm across ({t:.1} mm {}, {gap:.2} mm washers); parts list: bom.csv",
        stack.layer_count(),
        fab.material.name
    );
    doc = doc.add(text(MARGIN, h - 14.0, TEXT, foot));
    doc = doc.add(text(
        MARGIN,
        h - 10.0,
        TEXT,
        "Each row: the pin (grey) with its e-clips (black), plates (buff), washers (dark grey), spacers (blue).",
    ));
    super::svg::finish(doc)
}

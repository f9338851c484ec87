//! The drawings render (resvg), at 1 mm per user unit, and every output is reproducible.
//! The PNGs are kept in cargo's test scratch folder (`CARGO_TARGET_TMPDIR`, under the
//! target folder wherever `CARGO_TARGET_DIR` puts it), in drawings/, for a person to look at.

use synth::design::Design;
use synth::pipeline::{Options, analyse};
use synth::templates::template;

fn outputs(name: &str) -> Vec<synth::output::OutputFile> {
    let d = Design::from_toml_str(template(name).unwrap(), name).unwrap();
    let an = analyse(&d, &Options::default()).unwrap();
    synth::output_files(&an).unwrap()
}

#[test]
fn drawings_render_to_scale() {
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    for name in ["rook", "rook-initial"] {
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("drawings").join(name);
        std::fs::create_dir_all(&dir).unwrap();
        for f in outputs(name).iter().filter(|f| f.name.ends_with(".svg")) {
            let text = std::str::from_utf8(&f.bytes).unwrap();
            let tree = resvg::usvg::Tree::from_str(text, &opt).unwrap_or_else(|e| panic!("{}: {e}", f.name));
            // The size in mm as written, and as resvg reads it (96 px per inch).
            let w_attr: f64 =
                text.split("width=\"").nth(1).unwrap().split("mm").next().unwrap().parse().unwrap();
            let size = tree.size();
            assert!(
                (size.width() as f64 - w_attr * 96.0 / 25.4).abs() < 0.5,
                "{}: {} px vs {w_attr} mm",
                f.name,
                size.width()
            );
            let scale = 2.0;
            let (w, h) = ((size.width() * scale).ceil() as u32, (size.height() * scale).ceil() as u32);
            let mut pix = resvg::tiny_skia::Pixmap::new(w, h).unwrap();
            resvg::render(&tree, resvg::tiny_skia::Transform::from_scale(scale, scale), &mut pix.as_mut());
            let dark = pix
                .pixels()
                .iter()
                .filter(|p| p.alpha() > 0 && (p.red() as u32 + p.green() as u32 + p.blue() as u32) < 300)
                .count();
            assert!(dark > 500, "{}: blank ({dark} dark pixels)", f.name);
            pix.save_png(dir.join(f.name.replace(".svg", ".png"))).unwrap();
        }
    }
}

#[test]
fn two_runs_give_the_same_bytes() {
    let a = outputs("rook");
    let b = outputs("rook");
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.name, y.name);
        assert!(x.bytes == y.bytes, "{} differs between runs", x.name);
    }
}

/// The boxes of every element of class `label` (their `data-box`: x y w h, mm).
fn label_boxes(svg: &str) -> Vec<(String, [f64; 4])> {
    let mut out = Vec::new();
    for chunk in svg.split("<text").skip(1) {
        let head = chunk.split('>').next().unwrap_or("");
        if !head.contains("class=\"label\"") {
            continue;
        }
        let Some(b) = head.split("data-box=\"").nth(1).and_then(|r| r.split('"').next()) else { continue };
        let v: Vec<f64> = b.split_whitespace().map(|x| x.parse().unwrap()).collect();
        let body = chunk.split('>').nth(1).unwrap_or("").split('<').next().unwrap_or("").to_string();
        out.push((body, [v[0], v[1], v[2], v[3]]));
    }
    out
}

#[test]
fn labels_of_the_assembly_and_the_sheets_do_not_overlap() {
    for name in ["rook", "rook-initial"] {
        for f in outputs(name).iter().filter(|f| f.name == "assembly.svg" || f.name.starts_with("parts")) {
            if !f.name.ends_with(".svg") {
                continue;
            }
            let boxes = label_boxes(std::str::from_utf8(&f.bytes).unwrap());
            assert!(boxes.len() > 10, "{} {}: {} labels", name, f.name, boxes.len());
            for (i, (ta, a)) in boxes.iter().enumerate() {
                for (tb, b) in &boxes[i + 1..] {
                    let apart = a[0] + a[2] <= b[0]
                        || b[0] + b[2] <= a[0]
                        || a[1] + a[3] <= b[1]
                        || b[1] + b[3] <= a[1];
                    assert!(apart, "{name} {}: {ta:?} and {tb:?} overlap", f.name);
                }
            }
        }
    }
}

/// Every text's box on the page (usvg's laid-out bounding box, user units = mm) and its string.
fn text_boxes(tree: &resvg::usvg::Tree) -> Vec<(String, [f64; 4])> {
    fn walk(g: &resvg::usvg::Group, out: &mut Vec<(String, [f64; 4])>) {
        for n in g.children() {
            match n {
                resvg::usvg::Node::Group(g) => walk(g, out),
                // A block of several lines (a part's label on the sheets) is checked by its
                // own boxes (`labels_of_the_assembly_and_the_sheets_do_not_overlap`).
                // So is a rotated text (an engraving along its part), whose upright box is
                // not its extent.
                resvg::usvg::Node::Text(t)
                    if t.chunks().len() == 1
                        && t.abs_transform().kx.abs() < 1e-6
                        && t.abs_transform().ky.abs() < 1e-6 =>
                {
                    // Canvas px at 96 per inch, back to the page's mm.
                    let b = t.abs_bounding_box();
                    let k = 25.4 / 96.0;
                    let s: String = t.chunks().iter().map(|c| c.text()).collect();
                    out.push((
                        s,
                        [b.x() as f64 * k, b.y() as f64 * k, b.width() as f64 * k, b.height() as f64 * k],
                    ));
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    walk(tree.root(), &mut out);
    out
}

/// The values of attribute `attr` of every element whose class list holds `class`.
fn attrs_of_class(svg: &str, class: &str, attr: &str) -> Vec<String> {
    let mut out = Vec::new();
    for chunk in svg.split('<').skip(1) {
        let head = chunk.split('>').next().unwrap_or("");
        let Some(classes) = head.split("class=\"").nth(1).and_then(|r| r.split('"').next()) else { continue };
        if !classes.split_whitespace().any(|c| c == class) {
            continue;
        }
        if attr == "#text" {
            out.push(chunk.split('>').nth(1).unwrap_or("").split('<').next().unwrap_or("").to_string());
        } else if let Some(v) = head.split(&format!("{attr}=\"")).nth(1).and_then(|r| r.split('"').next()) {
            out.push(v.to_string());
        }
    }
    out
}

/// The pictures' rules (docs/outputs.md, "Pictures"), on every SVG of both templates:
/// no two texts overlap (their laid-out boxes, resvg's layout with the system fonts);
/// every text lies on the page of the stated size; every axis title names a unit in
/// parentheses; every legend entry's key is drawn (an element of class `series` with
/// the same key).
#[test]
fn every_picture_keeps_its_texts_apart_on_the_page_with_units_and_legends() {
    for name in ["rook", "rook-initial"] {
        for f in outputs(name).iter().filter(|f| f.name.ends_with(".svg")) {
            picture_rules(&format!("{name} {}", f.name), std::str::from_utf8(&f.bytes).unwrap());
        }
    }
}

/// The same rules on the studies' pictures: a one-key sweep (markers, panels per unit),
/// a two-key sweep (the heat map) and the front, each written by the binary.
#[test]
fn the_studies_pictures_follow_the_same_rules() {
    let dir = tempfile::tempdir().unwrap();
    let rook = concat!(env!("CARGO_MANIFEST_DIR"), "/templates/rook.toml");
    let runs: [(&str, Vec<&str>); 3] = [
        ("sweep1", vec!["sweep", rook, "--vary", "segments.foot=40:60:4"]),
        ("sweep2", vec!["sweep", rook, "--vary", "segments.foot=40:60:3", "--vary", "segments.toe=30:45:3"]),
        // A quick front: its legs are other legs, its picture follows the same rules, and
        // it has the line under the title that says how they were found.
        ("front", vec!["front", rook, "--steps", "3", "--effort", "quick"]),
    ];
    for (tag, args) in runs {
        let out = dir.path().join(tag);
        let st = std::process::Command::new(env!("CARGO_BIN_EXE_synth"))
            .args(&args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(st.status.code().is_some_and(|c| c <= 1), "{tag}: {}", String::from_utf8_lossy(&st.stderr));
        let file = if tag == "front" { "front.svg" } else { "sweep.svg" };
        let text = std::fs::read_to_string(out.join(file)).unwrap();
        picture_rules(&format!("{tag} {file}"), &text);
        if tag == "front" {
            assert!(text.contains("Found by a quick search"), "the quick front does not say so");
        }
        assert!(!attrs_of_class(&text, "axis-title", "#text").is_empty(), "{tag}: no axis titles");
    }
}

/// The pictures' rules (docs/outputs.md, "Pictures") on one SVG: no two texts overlap
/// (their laid-out boxes, resvg's layout with the system fonts); every text lies on the
/// page of the stated size; every axis title names a unit in parentheses; every legend
/// entry's key is drawn (an element of class `series` with the same key).
fn picture_rules(what: &str, text: &str) {
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    let tree = resvg::usvg::Tree::from_str(text, &opt).unwrap();
    let (w, h) = (tree.size().width() as f64 * 25.4 / 96.0, tree.size().height() as f64 * 25.4 / 96.0);
    // usvg's size is in px at 96 dpi; the viewBox is in mm.
    let vb: Vec<f64> = text
        .split("viewBox=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((vb[2] - w).abs() < 0.1 && (vb[3] - h).abs() < 0.1, "{what}: {vb:?} vs {w} × {h} mm");
    let boxes = text_boxes(&tree);
    for (s, b) in &boxes {
        assert!(
            b[0] >= -0.01 && b[1] >= -0.01 && b[0] + b[2] <= vb[2] + 0.01 && b[1] + b[3] <= vb[3] + 0.01,
            "{what}: {s:?} at {b:?} leaves the page {} × {} mm",
            vb[2],
            vb[3]
        );
    }
    // Overlap: more than 0.3 mm both ways (a glyph's ascent box is a little generous).
    for (i, (sa, a)) in boxes.iter().enumerate() {
        for (sb, b) in &boxes[i + 1..] {
            let ox = (a[0] + a[2]).min(b[0] + b[2]) - a[0].max(b[0]);
            let oy = (a[1] + a[3]).min(b[1] + b[3]) - a[1].max(b[1]);
            assert!(ox < 0.3 || oy < 0.3, "{what}: {sa:?} {a:?} and {sb:?} {b:?} overlap");
        }
    }
    for t in attrs_of_class(text, "axis-title", "#text") {
        let unit = t.rsplit_once('(').map(|(_, u)| u.trim().trim_end_matches(')'));
        assert!(
            matches!(unit, Some(u) if !u.is_empty()) && t.contains(')'),
            "{what}: axis {t:?} has no unit"
        );
    }
    let drawn = attrs_of_class(text, "series", "data-key");
    for k in attrs_of_class(text, "legend-entry", "data-key") {
        assert!(drawn.contains(&k), "{what}: the legend's {k:?} is not drawn");
    }
}

/// Whether the segment `p`–`q` meets the box `b` (x y w h), by clipping (Liang–Barsky).
/// Written here again on purpose: the label placer under test uses `export::cut`'s, and a
/// fault there must not hide itself.
fn segment_meets_box(p: (f64, f64), q: (f64, f64), b: [f64; 4]) -> bool {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (den, num) in [(-dx, p.0 - b[0]), (dx, b[0] + b[2] - p.0), (-dy, p.1 - b[1]), (dy, b[1] + b[3] - p.1)]
    {
        if den == 0.0 {
            if num < 0.0 {
                return false;
            }
        } else {
            let t = num / den;
            if den < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// A number attribute of an element's head.
fn num_attr(head: &str, name: &str) -> Option<f64> {
    head.split(&format!(" {name}=\"")).nth(1)?.split('"').next()?.parse().ok()
}

/// The pictures that place labels (construction.svg's point names, assembly.svg's names
/// and dimensions): no label's box crosses a line drawn in its panel, widened by half
/// the line's stroke (a leader, which ends on its label's box, excepted), and each
/// sheet fits A2 (594 × 420 mm, ISO 216).
#[test]
fn labels_cross_no_line_and_the_assembly_fits_a2() {
    for name in ["rook", "rook-initial"] {
        for (file, panel) in [("construction.svg", "id=\"construction-"), ("assembly.svg", "id=\"posture-")] {
            let all = outputs(name);
            let f = all.iter().find(|f| f.name == file).unwrap();
            let text = std::str::from_utf8(&f.bytes).unwrap();
            if file == "assembly.svg" {
                let w: f64 =
                    text.split("width=\"").nth(1).unwrap().split("mm").next().unwrap().parse().unwrap();
                let h: f64 =
                    text.split("height=\"").nth(1).unwrap().split("mm").next().unwrap().parse().unwrap();
                assert!(w <= 594.0 && h <= 420.0, "{name} {file}: {w} × {h} mm is larger than A2");
            }
            let mut labels = 0;
            for chunk in text.split(panel).skip(1) {
                let boxes = label_boxes(chunk);
                labels += boxes.len();
                for part in chunk.split("<line").skip(1) {
                    let head = part.split('>').next().unwrap_or("");
                    if head.contains("class=\"leader\"") {
                        continue;
                    }
                    let (Some(x1), Some(y1), Some(x2), Some(y2)) = (
                        num_attr(head, "x1"),
                        num_attr(head, "y1"),
                        num_attr(head, "x2"),
                        num_attr(head, "y2"),
                    ) else {
                        continue;
                    };
                    let hw = num_attr(head, "stroke-width").unwrap_or(0.0) / 2.0;
                    for (t, b) in &boxes {
                        let g = [
                            b[0] - hw + 0.05,
                            b[1] - hw + 0.05,
                            b[2] + 2.0 * hw - 0.1,
                            b[3] + 2.0 * hw - 0.1,
                        ];
                        assert!(
                            !segment_meets_box((x1, y1), (x2, y2), g),
                            "{name} {file}: {t:?} {b:?} crosses the line ({x1}, {y1})–({x2}, {y2})"
                        );
                    }
                }
            }
            assert!(labels >= 7, "{name} {file}: {labels} labels");
        }
    }
}

/// view.html's data block is written as it is made, not through serde_json's values:
/// read back by serde_json, it is the text serde_json writes for what it read (its keys
/// sorted, its numbers shortest, nothing between the items), for both templates, the
/// rook-initial leg failing a check (its verdict a string) and the rook's passing (null).
#[test]
fn the_pages_data_is_the_text_serde_json_writes_for_it() {
    for name in ["rook", "rook-initial"] {
        let files = outputs(name);
        let page = files.iter().find(|f| f.name == "view.html").unwrap();
        let page = std::str::from_utf8(&page.bytes).unwrap();
        let data = page.split("<script id=\"data\" type=\"application/json\">").nth(1).unwrap();
        let data = data.split("</script>").next().unwrap().replace("<\\/", "</");
        let value: serde_json::Value = serde_json::from_str(&data).unwrap();
        assert_eq!(value.to_string(), data, "{name}");
        let frames = value["stroke"]["frames"].as_array().unwrap();
        assert_eq!(frames.len(), value["stroke"]["hip_deg"].as_array().unwrap().len(), "{name}");
        assert!(value["jump"]["frames"].as_array().is_some_and(|f| !f.is_empty()), "{name}");
        assert_eq!(value["verdict"].is_string(), name == "rook-initial", "{name}");
    }
}

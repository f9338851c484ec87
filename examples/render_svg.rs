//! Renders SVG files to PNG with resvg, the way the drawing tests do, for a person to
//! look at: `cargo run --release --example render_svg -- FILE.svg [MORE.svg …]` writes
//! FILE.png beside each (2 pixels per px at 96 dpi).

fn main() {
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    for path in std::env::args().skip(1) {
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("{path}: {e}");
                std::process::exit(2);
            }
        };
        let tree = match resvg::usvg::Tree::from_str(&text, &opt) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("{path}: {e}");
                std::process::exit(2);
            }
        };
        let scale = 2.0;
        let size = tree.size();
        let (w, h) = ((size.width() * scale).ceil() as u32, (size.height() * scale).ceil() as u32);
        let Some(mut pix) = resvg::tiny_skia::Pixmap::new(w.max(1), h.max(1)) else {
            eprintln!("{path}: cannot make a {w} × {h} image");
            std::process::exit(2);
        };
        resvg::render(&tree, resvg::tiny_skia::Transform::from_scale(scale, scale), &mut pix.as_mut());
        let out = std::path::Path::new(&path).with_extension("png");
        if let Err(e) = pix.save_png(&out) {
            eprintln!("{}: {e}", out.display());
            std::process::exit(2);
        }
        println!("{}", out.display());
    }
}

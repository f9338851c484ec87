//! `view.html`: one self-contained page (no network, no external scripts or fonts) that
//! shows the leg move. The poses are computed here and embedded as data; the page only
//! draws them.
//!
//! - **Stroke**: the linkage at the report's 201 hip angles from crouch to extended, drawn
//!   to scale in the sagittal plane (segments, horns, couplers, the body outline, the
//!   ground, the contact span, the Cg), with the gear model's ghost beside it; a slider
//!   and a play button; the joint errors against the gear model, μ of each four-bar and
//!   the closest pair of parts at the current angle.
//! - **Jump**: the simulated take-off of the linkage with every part's mass, played in
//!   real time or slowed: the tilt, the extension, lift-off, the system Cg's path and the
//!   velocity at lift-off.
//!
//! Coordinates are millimetres in the leg frame (x forward, z up, origin at the Tmt
//! joint, the ground at z = −link_width/2). Each joint marker is an SVG circle with the id
//! `marker-<joint>` whose centre is the joint.
//!
//! Entry point: [`view_html`].

use crate::jump::{Model, world_bars};
use crate::kinematics::{Anchor, FOURBARS, WorldPose};
use crate::parts::{PartKind, Parts};
use crate::pipeline::Analysis;
use std::fmt::Write as _;

fn mm(x: f64) -> f64 {
    (x * 1e5).round() / 1e2
}

fn kind(k: PartKind) -> u8 {
    match k {
        PartKind::Segment => 0,
        PartKind::InHorn(_) | PartKind::OutHorn(_) => 1,
        PartKind::Coupler(_) => 2,
        PartKind::Body => 3,
    }
}

/// The page's data as JSON text, written as it is made: the text serde_json writes for
/// the same values (`Value::to_string`: no spaces, the keys of each object in sorted
/// order, numbers by `zmij`'s shortest digits, a number that is not finite as null,
/// strings escaped as serde_json escapes them), without a tree of values first.
struct Json {
    s: String,
    /// Whether the innermost array or object has an item yet.
    started: Vec<bool>,
}

impl Json {
    fn new() -> Json {
        Json { s: String::with_capacity(1 << 18), started: Vec::new() }
    }

    /// The separator before an item, if one came before it.
    fn item(&mut self) {
        if let Some(st) = self.started.last_mut() {
            if *st {
                self.s.push(',');
            }
            *st = true;
        }
    }

    fn open(&mut self, c: char) -> &mut Self {
        self.item();
        self.s.push(c);
        self.started.push(false);
        self
    }

    fn close(&mut self, c: char) -> &mut Self {
        self.s.push(c);
        self.started.pop();
        self
    }

    fn arr(&mut self) -> &mut Self {
        self.open('[')
    }

    fn end_arr(&mut self) -> &mut Self {
        self.close(']')
    }

    fn obj(&mut self) -> &mut Self {
        self.open('{')
    }

    fn end_obj(&mut self) -> &mut Self {
        self.close('}')
    }

    /// An object's key: the keys must come in sorted order (serde_json's map is sorted).
    fn key(&mut self, k: &str) -> &mut Self {
        self.item();
        self.quoted(k);
        self.s.push(':');
        // The value that follows is this item's, not one of its own.
        if let Some(st) = self.started.last_mut() {
            *st = false;
        }
        self
    }

    fn num(&mut self, x: f64) -> &mut Self {
        self.item();
        if x.is_finite() {
            self.s.push_str(zmij::Buffer::new().format_finite(x));
        } else {
            self.s.push_str("null");
        }
        self
    }

    fn nums(&mut self, xs: &[f64]) -> &mut Self {
        self.arr();
        for &x in xs {
            self.num(x);
        }
        self.end_arr()
    }

    fn int(&mut self, n: u8) -> &mut Self {
        self.item();
        let _ = write!(self.s, "{n}");
        self
    }

    fn boolean(&mut self, b: bool) -> &mut Self {
        self.item();
        self.s.push_str(if b { "true" } else { "false" });
        self
    }

    fn null(&mut self) -> &mut Self {
        self.item();
        self.s.push_str("null");
        self
    }

    fn str(&mut self, v: &str) -> &mut Self {
        self.item();
        self.quoted(v);
        self
    }

    /// serde_json's escapes: \" \\ \b \f \n \r \t, the other control characters as \u00xx.
    fn quoted(&mut self, v: &str) {
        self.s.push('"');
        for c in v.chars() {
            match c {
                '"' => self.s.push_str("\\\""),
                '\\' => self.s.push_str("\\\\"),
                '\u{8}' => self.s.push_str("\\b"),
                '\u{c}' => self.s.push_str("\\f"),
                '\n' => self.s.push_str("\\n"),
                '\r' => self.s.push_str("\\r"),
                '\t' => self.s.push_str("\\t"),
                c if (c as u32) < 0x20 => {
                    let _ = write!(self.s, "\\u{:04x}", c as u32);
                }
                c => self.s.push(c),
            }
        }
        self.s.push('"');
    }
}

fn bars(j: &mut Json, parts: &Parts, w: &WorldPose) {
    j.arr();
    for p in &parts.parts {
        let (a, b) = (p.a.at(w, parts.heel_m), p.b.at(w, parts.heel_m));
        j.arr().num(mm(a.x)).num(mm(a.y)).num(mm(b.x)).num(mm(b.y)).int(kind(p.kind)).end_arr();
    }
    j.end_arr();
}

fn joints(j: &mut Json, w: &WorldPose, heel_m: f64) {
    j.obj();
    // Sorted: ankle, hip, knee, tmt.
    for (name, a) in
        [("ankle", Anchor::Ankle), ("hip", Anchor::Hip), ("knee", Anchor::Knee), ("tmt", Anchor::Tmt)]
    {
        let q = a.at(w, heel_m);
        j.key(name).arr().num(mm(q.x)).num(mm(q.y)).end_arr();
    }
    j.end_obj();
}

/// The page for an analysis.
pub fn view_html(an: &Analysis) -> String {
    let d = &an.design;
    let (parts, gear_parts) = (&an.takeoff.layout, &an.takeoff.gear_layout);
    let r = d.fabrication.link_width_m / 2.0;
    let path = &an.path;
    let mut j = Json::new();
    // The keys of every object in sorted order.
    j.obj();
    j.key("body").obj();
    j.key("rx").num(mm(d.body.length_m / 2.0)).key("rz").num(mm(d.body.height_m / 2.0));
    let shape = match d.body.shape {
        crate::design::BodyShape::Ellipse => "ellipse",
        crate::design::BodyShape::Box => "box",
    };
    j.key("shape").str(shape).end_obj();
    j.key("fails_colour").str(super::svg::FAILS_COLOUR);
    j.key("fourbars").arr();
    for s in &FOURBARS {
        j.str(s.label);
    }
    j.end_arr();
    j.key("ground_z").num(mm(-r));
    j.key("jump");
    match an.jump.linkage_massed.as_ref() {
        Ok(run) => jump_data(&mut j, an, run),
        Err(_) => {
            j.null();
        }
    }
    j.key("max_error_deg").num(d.linkage.max_error_rad.to_degrees());
    j.key("name").str(&d.name);
    j.key("span").arr().num(mm(-d.segments.heel_m)).num(mm(d.segments.toe_m)).end_arr();
    j.key("stroke").obj().key("frames").arr();
    for (k, (&h, w)) in path.hip_rad.iter().zip(&path.poses).enumerate() {
        let ideal = d.gear.posture_at(h);
        let gw = crate::takeoff::gear_pose(d, h);
        j.obj();
        j.key("bars");
        bars(&mut j, parts, w);
        let body_deg = (w.leg.dir.body_rad.to_degrees() * 100.0).round() / 100.0;
        j.key("body").arr().num(mm(w.leg.cg.x)).num(mm(w.leg.cg.y)).num(body_deg).end_arr();
        j.key("cg").arr().num(mm(w.leg.cg.x)).num(mm(w.leg.cg.y)).end_arr();
        j.key("closest");
        match &path.closest[k] {
            Some((n, dist)) => {
                j.arr().str(&n[0]).str(&n[1]).num(mm(*dist)).end_arr();
            }
            None => {
                j.null();
            }
        }
        let err: Vec<f64> = crate::kinematics::Joint::DRIVEN
            .iter()
            .enumerate()
            .map(|(i, jt)| ((path.joints_rad[i][k] - ideal.get(*jt)).to_degrees() * 1e3).round() / 1e3)
            .collect();
        j.key("err").nums(&err);
        j.key("gear");
        bars(&mut j, gear_parts, &gw);
        j.key("gear_cg").arr().num(mm(gw.leg.cg.x)).num(mm(gw.leg.cg.y)).end_arr();
        j.key("joints");
        joints(&mut j, w, d.segments.heel_m);
        let mu: Vec<f64> = path.mu_rad.iter().map(|m| (m[k].to_degrees() * 100.0).round() / 100.0).collect();
        j.key("mu").nums(&mu);
        j.end_obj();
    }
    j.end_arr();
    let hips: Vec<f64> = path.hip_rad.iter().map(|h| (h.to_degrees() * 1e4).round() / 1e4).collect();
    j.key("hip_deg").nums(&hips).end_obj();
    j.key("verdict");
    match super::cut::fails_line(an) {
        Some(v) => j.str(&v),
        None => j.null(),
    };
    j.key("width").num(mm(d.fabrication.link_width_m));
    j.end_obj();
    // `</` cannot end the data block early: JSON has no such sequence but a name could.
    let data = j.s.replace("</", "<\\/");
    PAGE.replace("{{NAME}}", &html_escape(&d.name))
        .replace("{{LINKAGE}}", crate::palette::LINKAGE)
        .replace("{{GEAR}}", crate::palette::GEAR)
        .replace("{{CG}}", crate::palette::CG)
        .replace("{{DATA}}", &data)
}

/// The simulated jump's frames: every millisecond (and never more than about 800
/// frames), and the last (lift-off).
fn jump_data(j: &mut Json, an: &Analysis, run: &crate::pipeline::JumpRun) {
    let d = &an.design;
    let l = &an.linkage;
    let parts = &an.takeoff.layout;
    let r = d.fabrication.link_width_m / 2.0;
    let jp = &run.jump;
    let model = Model::Linkage(l);
    let n = jp.samples.len();
    let stride = (n / 800).max(2);
    let mut times = Vec::new();
    let mut phases = Vec::new();
    j.obj();
    j.key("delay_s").num(run.solved_delay_s.unwrap_or(jp.delay_s));
    j.key("frames").arr();
    for (i, s) in jp.samples.iter().enumerate() {
        if i % stride != 0 && i + 1 != n {
            continue;
        }
        let Some(bs) = world_bars(d, model, parts, s) else { continue };
        j.obj().key("bars").arr();
        // The simulation's world has the floor at z = 0; the leg frame has it at −r.
        for ((_, a, b), p) in bs.iter().zip(&parts.parts) {
            j.arr().num(mm(a.x)).num(mm(a.y - r)).num(mm(b.x)).num(mm(b.y - r)).int(kind(p.kind)).end_arr();
        }
        j.end_arr();
        let body = crate::jump::world_point(d, model, s, Anchor::Cg);
        let angle = s.tilt_rad.to_degrees()
            + l.solve(s.hip_rad).map_or(0.0, |st| l.pose_world(&st).leg.dir.body_rad.to_degrees());
        j.key("body");
        match body {
            Some(p) => {
                j.arr().num(mm(p.x)).num(mm(p.y - r)).num((angle * 100.0).round() / 100.0).end_arr();
            }
            None => {
                j.null();
            }
        }
        j.key("cg").arr().num(mm(s.cg_m.x)).num(mm(s.cg_m.y - r)).end_arr();
        j.key("contacts").arr();
        for (x, f) in [(-d.segments.heel_m, s.forces.heel_n), (d.segments.toe_m, s.forces.tip_n)] {
            let p = s.toe_xz_m + nalgebra::Rotation2::new(s.tilt_rad) * nalgebra::Vector2::new(x, 0.0);
            j.arr().num(mm(p.x)).num(mm(p.y - r)).boolean(f > 1e-6).end_arr();
        }
        j.end_arr();
        j.key("v").num((s.cg_v_mps.norm() * 1e3).round() / 1e3);
        j.end_obj();
        times.push((s.t_s * 1e6).round() / 1e3);
        phases.push(jp.phases.get(s.phase).map_or("", |p| p.0.as_str()));
    }
    j.end_arr();
    j.key("liftoff");
    if jp.ending == crate::jump::Ending::LiftOff {
        j.obj();
        j.key("angle_deg").num((jp.angle_deg() * 100.0).round() / 100.0);
        j.key("hip_deg").num((jp.hip_at_liftoff_rad.to_degrees() * 100.0).round() / 100.0);
        j.key("omega_radps").num((jp.omega_radps * 100.0).round() / 100.0);
        j.key("t_ms").num((jp.liftoff_s * 1e6).round() / 1e3);
        j.key("v_mps").num((jp.speed_mps() * 1e3).round() / 1e3);
        j.key("vx").num(jp.v_mps.x).key("vz").num(jp.v_mps.y);
        j.end_obj();
    } else {
        j.null();
    }
    j.key("phase").arr();
    for p in phases {
        j.str(p);
    }
    j.end_arr();
    j.key("t_ms").nums(&times);
    j.end_obj();
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

const PAGE: &str = r##"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{{NAME}}: the leg, moving</title>
<style>
  body { font-family: system-ui, sans-serif; margin: 0; display: flex; flex-wrap: wrap; background: #fafafa; color: #222; }
  #stage { flex: 1 1 640px; min-width: 480px; }
  svg { width: 100%; height: calc(100vh - 70px); background: white; display: block; }
  #side { flex: 0 0 300px; padding: 12px; font-size: 13px; }
  #controls { padding: 8px 12px; display: flex; gap: 10px; align-items: center; flex-wrap: wrap; }
  #slider { flex: 1; min-width: 200px; }
  pre { font: 12px ui-monospace, monospace; white-space: pre-wrap; margin: 6px 0; }
  .legend { list-style: none; padding: 0; margin: 6px 0; }
  .legend span { display: inline-block; width: 18px; height: 4px; vertical-align: middle; margin-right: 6px; }
  .legend span.dot { width: 8px; height: 8px; border-radius: 50%; border: 1px solid #000; background: white; margin: 0 11px 0 1px; }
  .legend span.dot.filled { background: #000; }
  .legend span.ring { width: 8px; height: 8px; border-radius: 50%; border: 1.5px solid #000; background: none; margin: 0 11px 0 1px; }
  .legend span.dash { height: 0; border-top: 2px dashed; background: none; }
</style>
</head>
<body>
<div id="stage">
  <div id="controls">
    <select id="mode"><option value="stroke">stroke</option><option value="jump">jump</option></select>
    <button id="play">play</button>
    <select id="speed"><option value="1">real time</option><option value="0.1" selected>10× slower</option><option value="0.02">50× slower</option></select>
    <input id="slider" type="range" min="0" max="0" value="0" step="1">
    <span id="label"></span>
  </div>
  <svg id="view" xmlns="http://www.w3.org/2000/svg">
    <g id="world">
      <line id="ground" stroke="#555" stroke-width="0.6"/>
      <line id="span" stroke="#000" stroke-width="0.8" stroke-dasharray="3 2"/>
      <g id="ghost" opacity="0.35"></g>
      <polyline id="cgpath" fill="none" stroke="{{CG}}" stroke-width="0.5" stroke-dasharray="2 1.2"/>
      <ellipse id="body" fill="none" stroke="#555" stroke-width="0.5" stroke-dasharray="2 1"/>
      <g id="leg"></g>
      <g id="markers"></g>
      <line id="vel" stroke="{{CG}}" stroke-width="1.0" marker-end="url(#arrowhead)" visibility="hidden"/>
    </g>
    <defs><marker id="arrowhead" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="5" markerHeight="5" orient="auto-start-reverse"><path d="M0 0L10 5L0 10z" fill="{{CG}}"/></marker></defs>
    <g id="labels" font-size="4" font-family="system-ui, sans-serif" fill="#222"></g>
    <g id="scalebar"><line id="scalebar-line" stroke="#000" stroke-width="0.8"/><text id="scalebar-text" font-size="4" font-family="system-ui, sans-serif">50 mm</text></g>
    <text id="vel-label" font-size="4" font-family="system-ui, sans-serif" fill="{{CG}}" visibility="hidden"></text>
  </svg>
</div>
<div id="side">
  <h3 id="title">{{NAME}}</h3>
  <p id="verdict"></p>
  <label><input type="checkbox" id="ghost-toggle" checked> show the gear model (ghost)</label>
  <ul class="legend" id="legend">
    <li data-key="segments"><span style="background:{{LINKAGE}}"></span>segments (linkage)</li>
    <li data-key="horns"><span style="background:#e07b00"></span>horns</li>
    <li data-key="couplers"><span style="background:#2a9d2a"></span>couplers</li>
    <li data-key="ghost"><span style="background:{{GEAR}}"></span>gear model (ghost)</li>
    <li data-key="joints"><span class="dot"></span>hip, knee, ankle, Tmt joints</li>
    <li data-key="cg"><span class="ring"></span>system Cg; dashed: its path</li>
    <li data-key="body"><span class="dash" style="border-color:#555"></span>body outline</li>
    <li data-key="span"><span class="dash" style="border-color:#000"></span>ground contact span (heel to toe tip)</li>
    <li data-key="contacts"><span class="dot filled"></span>contact on the ground; open: off it</li>
    <li data-key="vel"><span style="background:{{CG}}"></span>&#x2192; lift-off velocity</li>
    <li data-key="scalebar"><span style="background:#000"></span>scale bar, 50 mm</li>
  </ul>
  <pre id="readout"></pre>
  <p>Millimetres, leg frame: x forward, z up, origin at the Tmt joint. Angles in degrees.</p>
</div>
<script id="data" type="application/json">{{DATA}}</script>
<script>
"use strict";
const D = JSON.parse(document.getElementById("data").textContent);
const NS = "http://www.w3.org/2000/svg";
const svg = document.getElementById("view"), world = document.getElementById("world");
const slider = document.getElementById("slider"), label = document.getElementById("label");
const readout = document.getElementById("readout"), modeSel = document.getElementById("mode");
const COLORS = ["{{LINKAGE}}", "#e07b00", "#2a9d2a", "{{LINKAGE}}"];
const WIDTHS = [D.width * 0.8, D.width * 0.45, D.width * 0.35, D.width * 0.5];
function pool(g, n, make) { while (g.childNodes.length < n) g.appendChild(make()); while (g.childNodes.length > n) g.removeChild(g.lastChild); return g.childNodes; }
function mkLine() { const l = document.createElementNS(NS, "line"); l.setAttribute("stroke-linecap", "round"); return l; }
function setBars(g, bars, ghost) {
  const ls = pool(g, bars.length, mkLine);
  bars.forEach((b, i) => { const l = ls[i]; l.setAttribute("x1", b[0]); l.setAttribute("y1", b[1]); l.setAttribute("x2", b[2]); l.setAttribute("y2", b[3]);
    l.setAttribute("stroke", ghost ? "{{GEAR}}" : COLORS[b[4]]); l.setAttribute("stroke-width", WIDTHS[b[4]]); l.setAttribute("stroke-opacity", b[4] === 0 && !ghost ? 0.8 : 1); });
}
const markers = document.getElementById("markers");
const names = ["hip", "knee", "ankle", "tmt"];
for (const n of names) { const c = document.createElementNS(NS, "circle"); c.id = "marker-" + n; c.setAttribute("r", D.width * 0.35); c.setAttribute("fill", "white"); c.setAttribute("stroke", "#000"); c.setAttribute("stroke-width", 0.4); markers.appendChild(c); }
const cgm = document.createElementNS(NS, "circle"); cgm.id = "marker-cg"; cgm.setAttribute("r", 2.2); cgm.setAttribute("fill", "none"); cgm.setAttribute("stroke", "{{CG}}"); cgm.setAttribute("stroke-width", 0.6); markers.appendChild(cgm);
const contactG = document.createElementNS(NS, "g"); markers.appendChild(contactG);
// Joint labels: outside the flipped world, so that text reads upright (page y = −z).
const labelsG = document.getElementById("labels");
for (const n of names) { const t = document.createElementNS(NS, "text"); t.id = "label-" + n; t.textContent = n === "tmt" ? "Tmt" : n; labelsG.appendChild(t); }
function setLabel(n, p, show) { const t = document.getElementById("label-" + n); t.setAttribute("x", p[0] + D.width * 0.6 + 1); t.setAttribute("y", -p[1] - D.width * 0.6 - 1); t.setAttribute("visibility", show ? "visible" : "hidden"); }
const ghostToggle = document.getElementById("ghost-toggle");
ghostToggle.addEventListener("change", () => { document.getElementById("ghost").setAttribute("visibility", ghostToggle.checked ? "visible" : "hidden"); });
// The frame: everything either mode reaches, z up.
let xs = [D.span[0], D.span[1]], zs = [D.ground_z];
const r = Math.max(D.body.rx, D.body.rz);
function grow(frames) { for (const f of frames) { for (const b of f.bars) { xs.push(b[0], b[2]); zs.push(b[1], b[3]); } if (f.cg) { xs.push(f.cg[0] - r, f.cg[0] + r); zs.push(f.cg[1] + r, f.cg[1] - r); } } }
grow(D.stroke.frames); if (D.jump) grow(D.jump.frames);
const x0 = Math.min(...xs) - 15, x1 = Math.max(...xs) + 15, z0 = Math.min(...zs) - 10, z1 = Math.max(...zs) + 15;
svg.setAttribute("viewBox", `${x0} ${-z1} ${x1 - x0} ${z1 - z0}`);
world.setAttribute("transform", "scale(1,-1)");
const ground = document.getElementById("ground");
ground.setAttribute("x1", x0); ground.setAttribute("x2", x1); ground.setAttribute("y1", D.ground_z); ground.setAttribute("y2", D.ground_z);
const span = document.getElementById("span");
span.setAttribute("x1", D.span[0]); span.setAttribute("x2", D.span[1]); span.setAttribute("y1", D.ground_z - 3); span.setAttribute("y2", D.ground_z - 3);
// The scale bar: 50 mm at the lower left, in page units (1 unit = 1 mm).
const sb = document.getElementById("scalebar-line"), sbt = document.getElementById("scalebar-text");
sb.setAttribute("x1", x0 + 8); sb.setAttribute("x2", x0 + 58); sb.setAttribute("y1", -z0 - 6); sb.setAttribute("y2", -z0 - 6);
sbt.setAttribute("x", x0 + 60); sbt.setAttribute("y", -z0 - 4.6);
const bodyEl = document.getElementById("body"); bodyEl.setAttribute("rx", D.body.rx); bodyEl.setAttribute("ry", D.body.rz);
const cgpath = document.getElementById("cgpath"), vel = document.getElementById("vel"), velLabel = document.getElementById("vel-label");
function setBody(b) { if (!b) return; bodyEl.setAttribute("cx", b[0]); bodyEl.setAttribute("cy", b[1]); bodyEl.setAttribute("transform", `rotate(${b[2]} ${b[0]} ${b[1]})`); }
function fmt(x, n) { return (x >= 0 ? " " : "") + x.toFixed(n); }
function esc(t) { return String(t).replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;"); }
function failing(t) { return `<span class="fails" style="color:${D.fails_colour}">${esc(t)}</span>`; }
const verdictEl = document.getElementById("verdict");
if (D.verdict) { verdictEl.innerHTML = failing(D.verdict); } else { verdictEl.textContent = "passes every check"; }
function drawStroke(i) {
  const f = D.stroke.frames[i];
  setBars(document.getElementById("leg"), f.bars, false);
  setBars(document.getElementById("ghost"), f.gear, true);
  for (const n of names) { const c = document.getElementById("marker-" + n); c.setAttribute("cx", f.joints[n][0]); c.setAttribute("cy", f.joints[n][1]); c.setAttribute("visibility", "visible"); setLabel(n, f.joints[n], true); }
  cgm.setAttribute("cx", f.cg[0]); cgm.setAttribute("cy", f.cg[1]); setBody(f.body);
  pool(contactG, 0, mkLine); vel.setAttribute("visibility", "hidden"); velLabel.setAttribute("visibility", "hidden");
  cgpath.setAttribute("points", D.stroke.frames.slice(0, i + 1).map(g => g.cg.join(",")).join(" "));
  const hip = D.stroke.hip_deg[i];
  label.textContent = `hip ${hip.toFixed(2)}°`;
  let t = esc(`${D.name}: stroke, hip ${hip.toFixed(2)}°\n\njoint errors vs gear model (°):\n`);
  // A joint past its bound here is drawn in the colour for "fails".
  ["knee", "ankle", "tmt"].forEach((j, k) => {
    const line = `  ${j.padEnd(6)}${fmt(f.err[k], 3)}`;
    t += (Math.abs(f.err[k]) > D.max_error_deg ? failing(line + "  past the bound") : esc(line)) + "\n";
  });
  t += esc(`  bound ±${D.max_error_deg.toFixed(1)}\n\ntransmission angle μ (°):\n`);
  D.fourbars.forEach((n, k) => t += esc(`  ${n.padEnd(6)} ${f.mu[k].toFixed(1)}\n`));
  if (f.closest) t += esc(`\nclosest pair:\n  ${f.closest[0]} × ${f.closest[1]}\n  ${f.closest[2].toFixed(2)} mm\n`);
  t += esc(`\nCg: linkage (${f.cg[0].toFixed(1)}, ${f.cg[1].toFixed(1)}), gear (${f.gear_cg[0].toFixed(1)}, ${f.gear_cg[1].toFixed(1)})`);
  readout.innerHTML = t;
}
function drawJump(i) {
  const J = D.jump, f = J.frames[i];
  setBars(document.getElementById("leg"), f.bars, false);
  pool(document.getElementById("ghost"), 0, mkLine);
  for (const n of names) { document.getElementById("marker-" + n).setAttribute("visibility", "hidden"); setLabel(n, [0, 0], false); }
  cgm.setAttribute("cx", f.cg[0]); cgm.setAttribute("cy", f.cg[1]); setBody(f.body);
  const cs = pool(contactG, f.contacts.length, () => document.createElementNS(NS, "circle"));
  f.contacts.forEach((c, k) => { const e = cs[k]; e.setAttribute("cx", c[0]); e.setAttribute("cy", c[1]); e.setAttribute("r", 1.6); e.setAttribute("fill", c[2] ? "#000" : "white"); e.setAttribute("stroke", "#000"); e.setAttribute("stroke-width", 0.4); });
  cgpath.setAttribute("points", J.frames.slice(0, i + 1).map(g => g.cg.join(",")).join(" "));
  const last = i === J.frames.length - 1 && J.liftoff;
  if (last) { const L = J.liftoff; vel.setAttribute("x1", f.cg[0]); vel.setAttribute("y1", f.cg[1]); vel.setAttribute("x2", f.cg[0] + L.vx * 20); vel.setAttribute("y2", f.cg[1] + L.vz * 20); vel.setAttribute("visibility", "visible");
    velLabel.textContent = `${L.v_mps.toFixed(2)} m/s at ${L.angle_deg.toFixed(1)}°`; velLabel.setAttribute("x", f.cg[0] + L.vx * 20 + 2); velLabel.setAttribute("y", -(f.cg[1] + L.vz * 20)); velLabel.setAttribute("visibility", "visible"); }
  else { vel.setAttribute("visibility", "hidden"); velLabel.setAttribute("visibility", "hidden"); }
  label.textContent = `t ${J.t_ms[i].toFixed(1)} ms (${J.phase[i]})`;
  let t = `${D.name}: simulated take-off\nlinkage, every part's mass\nhold ${J.delay_s.toFixed(3)} s\n\nt ${J.t_ms[i].toFixed(1)} ms from release\nphase: ${J.phase[i]}\nCg speed ${f.v.toFixed(3)} m/s\n`;
  if (J.liftoff) { const L = J.liftoff; t += `\nlift-off at ${L.t_ms.toFixed(1)} ms:\n  ${L.v_mps.toFixed(3)} m/s at ${L.angle_deg.toFixed(1)}° from +x\n  ω ${L.omega_radps.toFixed(2)} rad/s\n  hip ${L.hip_deg.toFixed(1)}°\n`; }
  readout.textContent = t;
}
let mode = "stroke";
function frames() { return mode === "stroke" ? D.stroke.frames : D.jump.frames; }
function draw() { const i = +slider.value; if (mode === "stroke") drawStroke(i); else drawJump(i); }
function setMode(m) { mode = (m === "jump" && D.jump) ? "jump" : "stroke"; modeSel.value = mode; slider.max = frames().length - 1; slider.value = 0; draw(); }
slider.addEventListener("input", draw);
modeSel.addEventListener("change", () => setMode(modeSel.value));
if (!D.jump) modeSel.options[1].disabled = true;
let playing = null;
document.getElementById("play").addEventListener("click", () => {
  if (playing) { cancelAnimationFrame(playing); playing = null; return; }
  const start = performance.now(), speed = +document.getElementById("speed").value;
  const n = frames().length;
  const step = now => {
    const el = (now - start) / 1000;
    let i;
    if (mode === "stroke") i = Math.min(n - 1, Math.floor(el / 2.0 * (n - 1)));
    else { const t = D.jump.t_ms[0] + el * 1000 * speed; i = D.jump.t_ms.findIndex(x => x >= t); if (i < 0) i = n - 1; }
    slider.value = i; draw();
    playing = i < n - 1 ? requestAnimationFrame(step) : null;
  };
  playing = requestAnimationFrame(step);
});
setMode("stroke");
</script>
</body>
</html>
"##;

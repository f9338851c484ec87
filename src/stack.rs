//! The leg as plates in layers: which layer each part is cut into, the plates that
//! makes, and what goes through each pin (docs/fabrication.md#the-plate-stack).
//!
//! Every part ([`crate::parts::Part`]: a segment, the body's strut, a horn, a coupler)
//! gets a layer. A rigid body's parts in one layer are one **plate**, and every plate of
//! a segment carries the whole segment bar too, so that the plates of one body are held
//! together by the body's own two pins (the toe and the body bracket have one pin each:
//! their plates are riveted at a fixing hole besides). The solver picks the layers so
//! that:
//! - two plates in one layer never come closer than the clearance anywhere in the
//!   stroke: no two plates of different bodies share a layer where they meet, pinned
//!   pairs included (a shared hole is a meeting);
//! - every pin passes through its plates, one per layer, and through a spacer sleeve (a
//!   link width across, at most [`MAX_SPACERS`] a pin) in each layer between them that
//!   holds none of them; a spacer keeps clear of the plates and spacers of its layer as a
//!   plate does (two plates pinned together are in neighbouring layers, or a spacer apart,
//!   or one body is a clevis with the other between its plates);
//! - the plates of the toe and of the body bracket are in adjacent layers (their rivet
//!   passes through nothing else).
//!
//! Of the assignments that do, it takes the one with the fewest layers, then the fewest
//! plates and spacers (the first such in a fixed order of search), and numbers the layers so that
//! the body bracket's first plate is layer 0. `[linkage.<fourbar>] layer` fixes that
//! four-bar's coupler's layer.
//!
//! The depth-first search looks ahead (forward checking on bit masks): a branch ends once
//! a part left has no layer that the parts set leave it, or the last part of a pin has no
//! layer in which the pin's rule holds. That cuts only branches no stack completes, so
//! the stack is the plain search's, in far fewer nodes where there is none. Once it has
//! a stack, a branch also ends when its fewest plates (`Solver::plates_at_least`)
//! cannot beat it: that cuts only branches no better stack completes.
//!
//! Entry points: [`solve`], [`Stack`].

use crate::design::Design;
use crate::kinematics::{Anchor, CHAIN, FOURBARS, Rigid};
use crate::parts::{PartKind, Parts};

/// Most layers a stack may have.
pub const MAX_LAYERS: usize = 9;

/// Most spacers one pin may carry.
pub const MAX_SPACERS: usize = 2;

/// Every pin of the parts, each once, in part order: the solver's spacer `k` (index
/// `parts.parts.len() + k` in its `conflict`) sits on pin `k`.
pub fn pin_anchors(parts: &Parts) -> Vec<Anchor> {
    let mut anchors: Vec<Anchor> = Vec::new();
    for p in &parts.parts {
        for a in &p.pins {
            if !anchors.contains(a) {
                anchors.push(*a);
            }
        }
    }
    anchors
}

/// Most search nodes the solver visits for one number of layers before it gives up on it.
const NODE_BUDGET: usize = 4_000_000;

/// A hole that is not a joint: a rivet that holds a body's plates together, or a
/// bracket's mounting hole.
#[derive(Debug, Clone, PartialEq)]
pub struct Fixing {
    /// Its name (`toe fix`, `body fix 1`, …).
    pub name: String,
    /// The bar it lies on: from.
    pub from: Anchor,
    /// To.
    pub to: Anchor,
    /// Where along it, 0 at `from`, 1 at `to`.
    pub at: f64,
}

/// One plate: the parts of one rigid body cut as one contour in one layer.
#[derive(Debug, Clone, PartialEq)]
pub struct Plate {
    /// Its name: the body's and the layer (`shin.L+1`, `body_bracket.L0`).
    pub name: String,
    /// The rigid body it belongs to.
    pub rigid: Rigid,
    /// Its layer.
    pub layer: i64,
    /// Its parts (indices into [`Parts::parts`]): the body's segment bar first, where it
    /// has one, then the parts cut in this layer.
    pub members: Vec<usize>,
    /// Its fixing holes.
    pub fixings: Vec<Fixing>,
}

/// What one pin passes through.
#[derive(Debug, Clone, PartialEq)]
pub struct PinStack {
    /// Its name, as on the cut sheet (`knee`, `ankle A`, `toe fix`).
    pub name: String,
    /// The plates on it (indices into [`Stack::plates`]), in layer order.
    pub plates: Vec<usize>,
    /// Whether it is a joint of the leg or a four-bar (the plates turn on it) rather
    /// than a rivet or mounting hole (they do not).
    pub turning: bool,
    /// Where it is: the point of the leg (`None` for a fixing hole).
    pub anchor: Option<Anchor>,
    /// The layers between its plates that hold none of them, filled by a spacer sleeve
    /// of the link's width on the pin.
    pub spacers: Vec<i64>,
}

impl PinStack {
    /// The lowest and highest layer it passes through.
    pub fn span(&self, stack: &Stack) -> (i64, i64) {
        let l = |k: &usize| stack.plates[*k].layer;
        (self.plates.iter().map(l).min().unwrap_or(0), self.plates.iter().map(l).max().unwrap_or(0))
    }
}

/// The solved stack.
#[derive(Debug, Clone, PartialEq)]
pub struct Stack {
    /// Each part's layer (indices as [`Parts::parts`]).
    pub part_layers: Vec<i64>,
    /// Every plate: the chain's bodies from the body bracket to the toe, then the couplers.
    pub plates: Vec<Plate>,
    /// Every pin and fixing hole.
    pub pins: Vec<PinStack>,
    /// Whether the layers satisfy every rule. When no assignment of at most
    /// [`MAX_LAYERS`] layers does, this is `false` and the stack is the design's layers
    /// (segments in 0, each four-bar's parts in its `layer`), which the interference
    /// check then finds at fault.
    pub solved: bool,
}

impl Stack {
    /// The parts as this plate stack builds them: each part in its layer, and
    /// where a body has more than one plate, its segment bar again in each further plate
    /// (appended after the parts, named `<bar>_<layer>` as `shin_L+1`, with no mass of its
    /// own), so that the parts' indices stay those of `parts`.
    pub fn layered(&self, parts: &Parts) -> Parts {
        let stack = self;
        let mut out = parts.clone();
        for (p, l) in out.parts.iter_mut().zip(&stack.part_layers) {
            p.layer = *l;
        }
        for plate in &stack.plates {
            for &m in &plate.members {
                let p = &parts.parts[m];
                if stack.part_layers[m] != plate.layer {
                    out.parts.push(crate::parts::Part {
                        name: format!("{}_{}", p.name, layer_label(plate.layer)),
                        layer: plate.layer,
                        mass_kg: 0.0,
                        inertia_kgm2: 0.0,
                        ..p.clone()
                    });
                }
            }
        }
        out
    }

    /// The lowest and highest layer.
    pub fn range(&self) -> (i64, i64) {
        let l = self.plates.iter().map(|p| p.layer);
        (l.clone().min().unwrap_or(0), l.max().unwrap_or(0))
    }

    /// The number of layers.
    pub fn layer_count(&self) -> usize {
        let (lo, hi) = self.range();
        (hi - lo + 1) as usize
    }

    /// The stack's thickness across the plane: every layer's plate and a `gap_m` washer
    /// between neighbours, m.
    pub fn thickness_m(&self, plate_m: f64, gap_m: f64) -> f64 {
        let n = self.layer_count() as f64;
        n * plate_m + (n - 1.0) * gap_m
    }

    /// The plates of one rigid body.
    pub fn of(&self, r: Rigid) -> impl Iterator<Item = &Plate> {
        self.plates.iter().filter(move |p| p.rigid == r)
    }
}

/// The segment bar (or the body's strut) of a rigid body: the part every plate of it carries.
fn base_of(parts: &Parts, r: Rigid) -> Option<usize> {
    parts.parts.iter().position(|p| p.rigid == r && matches!(p.kind, PartKind::Segment | PartKind::Body))
}

/// The rigid bodies in plate order: the chain, then the couplers present.
fn rigids(parts: &Parts) -> Vec<Rigid> {
    let mut out: Vec<Rigid> = CHAIN.to_vec();
    out.extend(FOURBARS.iter().map(|s| Rigid::Coupler(s.name)).filter(|r| parts.of(*r).next().is_some()));
    out
}

/// Name of a rigid body's plates.
fn plate_stem(r: Rigid) -> String {
    if r == Rigid::Body { "body_bracket".to_string() } else { r.name() }
}

/// A layer as written in a plate's name: `L0`, `L+1`, `L-2`.
pub fn layer_label(layer: i64) -> String {
    if layer == 0 { "L0".to_string() } else { format!("L{layer:+}") }
}

/// The layers a pin's spacers fill: those between its plates (`l`, sorted) that hold
/// none of them.
fn gaps(l: &[i64]) -> Vec<i64> {
    match (l.first(), l.last()) {
        (Some(&lo), Some(&hi)) => (lo..=hi).filter(|g| !l.contains(g)).collect(),
        _ => Vec::new(),
    }
}

/// The indices of a mask's set bits, lowest first.
fn bits(mut m: u128) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (m != 0).then(|| {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            i
        })
    })
}

/// Whether a body's plates need a rivet besides its pins: it has one pin of its own.
fn single_pin(parts: &Parts, r: Rigid) -> bool {
    base_of(parts, r).is_some_and(|b| parts.parts[b].pins.len() < 2)
}

struct Solver<'a> {
    parts: &'a Parts,
    conflict: &'a dyn Fn(usize, usize) -> bool,
    /// Variables in search order (part indices).
    order: Vec<usize>,
    /// Each part's rigid body index (into `rigids`).
    rigid_of: Vec<usize>,
    rigids: Vec<Rigid>,
    base: Vec<Option<usize>>,
    /// Fixed layers relative to the body bracket's base: (part, offset).
    fixed: Vec<Option<i64>>,
    /// Checks to run once the variable at this search position is set.
    ready: Vec<Vec<Check>>,
    /// Every check, with the parts whose layers it depends on: the look-ahead tries the
    /// layers of a part that is the last one unset of a check.
    watched: Vec<(Check, u128)>,
    /// Each pin's parts that its plates depend on (every part of the bodies it touches).
    pin_deps: Vec<u128>,
    /// The parts each pin's spacer keeps out of its layer (bit j: part j): those that
    /// meet it, or whose body's bar does.
    spacer_keeps_out: Vec<u128>,
    /// Each pin's pins whose spacers clash with its own in one layer (bit j: pin j).
    spacer_clashes: Vec<u32>,
    /// The pins, as [`pin_anchors`].
    anchors: Vec<Anchor>,
    /// Each pin's rigid bodies that can put a plate on it (a part of theirs holds it).
    pin_rigids: Vec<Vec<usize>>,
    /// Each pin's rigid bodies that can meet its spacer (a part of theirs does).
    spacer_rigids: Vec<Vec<usize>>,
    span: i64,
    layer: Vec<Option<i64>>,
    best: Option<(usize, Vec<i64>)>,
    nodes: usize,
    /// Bit masks over the parts (bit i: part i), so that a search node allocates nothing:
    /// each rigid body's parts, its base bar, the parts set in each layer, the parts on
    /// each pin, the parts each part clashes with, and the parts each pin's spacer meets.
    parts_of: Vec<u128>,
    base_bit: Vec<u128>,
    in_layer: [u128; MAX_LAYERS],
    on_pin: Vec<u128>,
    clashes: Vec<u128>,
    spacer_meets: Vec<u128>,
    /// The parts each part keeps out of its layer (bit j: part j): those of other bodies
    /// that clash with it or its body's bar, or whose bar clashes with either (a part
    /// puts its body's plate, and so its bar, in its layer).
    excludes: Vec<u128>,
    /// The parts the parts set in each layer keep out of it: what forward checking
    /// prunes with (a part left with no layer ends the branch).
    blocked: [u128; MAX_LAYERS],
    /// The parts set so far.
    set: u128,
    /// Whether the search looks ahead (forward checking): it then prunes the branches
    /// that cannot be completed, sooner than the checks alone would, and finds the same
    /// stack in fewer nodes. Off only to test that it does.
    look_ahead: bool,
    /// Whether a branch ends once even its fewest plates cannot beat the best stack so
    /// far ([`Solver::plates_at_least`]), not only the plates it has: the same stack (no
    /// completion of a branch it ends is better), in fewer nodes. Off only to test that.
    bound: bool,
    /// The parts whose layer is fixed relative to the body bracket's bar.
    fixed_bits: u128,
}

#[derive(Debug, Clone, Copy)]
enum Check {
    /// The plates carrying pin `anchors[k]` one a layer, a spacer clear of the plates in
    /// every layer between them that holds none.
    Pin(usize),
    /// A one-pin body's plates in adjacent layers.
    Contiguous(usize),
}

impl Solver<'_> {
    /// The layers (bit l: layer l) the plates of rigid body `r` are in so far.
    fn layers_of(&self, r: usize) -> u32 {
        (0..self.span as usize)
            .filter(|&l| self.parts_of[r] & self.in_layer[l] != 0)
            .fold(0, |m, l| m | 1 << l)
    }

    /// The parts of rigid body `r`'s plate in layer `l`: its parts set there, and its bar.
    fn members(&self, r: usize, l: i64) -> u128 {
        self.base_bit[r] | (self.parts_of[r] & self.in_layer[l as usize])
    }

    fn plate_count(&self) -> usize {
        (0..self.rigids.len()).map(|r| self.layers_of(r).count_ones() as usize).sum()
    }

    /// The fewest plates and spacers any completion of the parts set so far has: their
    /// plates, one more for each body none of whose parts is set yet (every part takes a
    /// layer, so each such body brings a plate), and the spacers of each pin whose plates
    /// are all set (the layers between them that hold none: no part set later changes
    /// them; the other pins' spacers only add).
    fn plates_at_least(&self) -> usize {
        let unstarted = self.parts_of.iter().filter(|&&m| m != 0 && m & self.set == 0).count();
        let spacers: usize = (0..self.anchors.len())
            .filter(|&k| self.pin_deps[k] & !self.set == 0)
            .filter_map(|k| self.pin_layers(k))
            .map(|l| Solver::gap_layers(l).count_ones() as usize)
            .sum();
        self.plate_count() + unstarted + spacers
    }

    /// Whether part `i`, just set, keeps its layer clear of the other bodies there.
    fn clear(&self, i: usize) -> bool {
        let Some(l) = self.layer[i] else { return true };
        let r = self.rigid_of[i];
        let mine = self.members(r, l);
        (0..self.rigids.len()).filter(|&s| s != r).all(|s| {
            if self.layers_of(s) & 1 << l == 0 {
                return true;
            }
            let theirs = self.members(s, l);
            bits(mine).all(|a| self.clashes[a] & theirs == 0)
        })
    }

    /// The layers of the plates on pin `k` (bit l: layer l), or `None` where two share a
    /// layer.
    fn pin_layers(&self, k: usize) -> Option<u32> {
        let (mut mask, mut count) = (0u32, 0u32);
        for &r in &self.pin_rigids[k] {
            for l in bits(self.layers_of(r) as u128) {
                if self.members(r, l as i64) & self.on_pin[k] != 0 {
                    mask |= 1 << l;
                    count += 1;
                }
            }
        }
        (mask.count_ones() == count).then_some(mask)
    }

    /// The layers a pin's spacers fill: those between its plates that hold none of them.
    fn gap_layers(mask: u32) -> u32 {
        if mask == 0 {
            return 0;
        }
        let (lo, hi) = (mask.trailing_zeros(), 31 - mask.leading_zeros());
        let span = if hi - lo == 31 { u32::MAX } else { ((1u32 << (hi - lo + 1)) - 1) << lo };
        span & !mask
    }

    /// Whether pin `k`'s spacer in layer `g` keeps clear of the plates set there.
    fn spacer_clear(&self, k: usize, g: i64) -> bool {
        self.spacer_rigids[k]
            .iter()
            .copied()
            .filter(|&r| self.layers_of(r) & 1 << g != 0)
            .all(|r| self.members(r, g) & self.spacer_meets[k] == 0)
    }

    fn holds(&self, c: Check) -> bool {
        match c {
            Check::Contiguous(r) => {
                let m = self.layers_of(r);
                m == 0 || {
                    let run = m >> m.trailing_zeros();
                    run & (run + 1) == 0
                }
            }
            Check::Pin(k) => match self.pin_layers(k) {
                None => false,
                Some(l) => {
                    let gaps = Solver::gap_layers(l);
                    gaps.count_ones() as usize <= MAX_SPACERS
                        && bits(gaps as u128).all(|g| self.spacer_clear(k, g as i64))
                        && (!self.look_ahead || self.spacers_apart(k, gaps))
                }
            },
        }
    }

    /// Whether pin `k`'s spacers (in the layers `gaps`) keep clear of the spacers of the
    /// pins whose plates are all set (their spacers' layers are then final).
    fn spacers_apart(&self, k: usize, gaps: u32) -> bool {
        gaps == 0
            || bits(self.spacer_clashes[k] as u128).all(|j| {
                self.pin_deps[j] & !self.set != 0
                    || self.pin_layers(j).is_none_or(|l| Solver::gap_layers(l) & gaps == 0)
            })
    }

    /// The spacers of a complete assignment, (pin, layer), where every one keeps clear of
    /// the plates and the other spacers of its layer; `None` where one does not.
    fn spacers(&self) -> Option<Vec<(usize, i64)>> {
        let mut out = Vec::new();
        for k in 0..self.anchors.len() {
            for g in bits(Solver::gap_layers(self.pin_layers(k)?) as u128) {
                if !self.spacer_clear(k, g as i64) {
                    return None;
                }
                out.push((k, g as i64));
            }
        }
        let n = self.parts.parts.len();
        for (a, &(k, g)) in out.iter().enumerate() {
            if out[a + 1..].iter().any(|&(j, h)| h == g && (self.conflict)(n + k, n + j)) {
                return None;
            }
        }
        Some(out)
    }

    fn search(&mut self, k: usize) {
        self.nodes += 1;
        if self.nodes > NODE_BUDGET {
            return;
        }
        let least = if self.bound { self.plates_at_least() } else { self.plate_count() };
        if self.best.as_ref().is_some_and(|(b, _)| least >= *b) {
            return;
        }
        if k == self.order.len() {
            let Some(spacers) = self.spacers() else { return };
            let cost = self.plate_count() + spacers.len();
            if self.best.as_ref().is_none_or(|(b, _)| cost < *b) {
                let l: Vec<i64> = self.layer.iter().map(|l| l.unwrap_or(0)).collect();
                self.best = Some((cost, l));
            }
            return;
        }
        let i = self.order[k];
        let body_base = self.base[0].and_then(|b| self.layer[b]);
        let values: Vec<i64> = match (self.fixed[i], body_base) {
            (Some(off), Some(b)) => vec![b + off],
            _ => (0..self.span).collect(),
        };
        for v in values {
            if !(0..self.span).contains(&v) || (self.look_ahead && self.blocked[v as usize] & 1 << i != 0) {
                continue;
            }
            let before = self.blocked;
            self.layer[i] = Some(v);
            self.in_layer[v as usize] |= 1 << i;
            self.set |= 1 << i;
            // (With the look-ahead, `blocked` has said so already.)
            debug_assert!(!self.look_ahead || self.clear(i));
            if self.look_ahead {
                self.blocked[v as usize] |= self.excludes[i];
            }
            if (self.look_ahead || self.clear(i)) && self.ready[k].iter().all(|&c| self.holds(c)) {
                if self.look_ahead {
                    // The pins whose plates are now all set have their spacers' layers: a
                    // part set later keeps its plate out of them where it would meet one.
                    for c in 0..self.ready[k].len() {
                        if let Check::Pin(p) = self.ready[k][c]
                            && let Some(l) = self.pin_layers(p)
                        {
                            for g in bits(Solver::gap_layers(l) as u128) {
                                self.blocked[g] |= self.spacer_keeps_out[p];
                            }
                        }
                    }
                }
                if !self.look_ahead || self.every_part_has_a_layer() {
                    self.search(k + 1);
                }
            }
            self.set &= !(1u128 << i);
            self.blocked = before;
            self.in_layer[v as usize] &= !(1u128 << i);
            self.layer[i] = None;
        }
    }

    /// Forward checking: whether every part not yet set still has a layer open to it (one
    /// that no part set keeps it out of; for a part whose layer is fixed, the one layer it
    /// may take once the body bracket's bar is set), and the last part unset of each check
    /// a layer in which the check holds.
    fn every_part_has_a_layer(&mut self) -> bool {
        let open = !self.set & self.all_parts();
        let everywhere = self.blocked[..self.span as usize].iter().fold(u128::MAX, |m, b| m & b);
        if everywhere & open & !self.fixed_bits != 0 {
            return false;
        }
        let body_base = self.base[0].and_then(|b| self.layer[b]);
        if let Some(b) = body_base
            && !bits(open & self.fixed_bits).all(|j| {
                let l = b + self.fixed[j].unwrap_or(0);
                (0..self.span).contains(&l) && self.blocked[l as usize] & 1 << j == 0
            })
        {
            return false;
        }
        // A check with one part left unset: once that part is set, the check is final
        // (the plates on its pin are then all set, and a plate set later in a spacer's
        // layer only adds a clash), so some layer of that part must pass every such check.
        let mut last = 0u128;
        for (_, deps) in &self.watched {
            let unset = deps & open;
            if unset.count_ones() == 1 {
                last |= unset;
            }
        }
        bits(last).all(|j| {
            (0..self.span).any(|v| {
                let fixed_here = match (self.fixed[j], body_base) {
                    (Some(off), Some(b)) => b + off == v,
                    _ => true,
                };
                fixed_here && self.blocked[v as usize] & 1 << j == 0 && self.passes_with(j, v)
            })
        })
    }

    /// Whether every check that part `j` is the last one unset of holds with `j` in layer `v`.
    fn passes_with(&mut self, j: usize, v: i64) -> bool {
        let open = !self.set & self.all_parts();
        self.in_layer[v as usize] |= 1 << j;
        self.set |= 1 << j;
        let ok = self.watched.iter().filter(|(_, deps)| deps & open == 1 << j).all(|&(c, _)| self.holds(c));
        self.set &= !(1u128 << j);
        self.in_layer[v as usize] &= !(1u128 << j);
        ok
    }

    /// Every part's bit.
    fn all_parts(&self) -> u128 {
        let n = self.parts.parts.len();
        if n >= 128 { u128::MAX } else { (1u128 << n) - 1 }
    }
}

/// The layers of a leg's parts.
///
/// `conflict(i, j)` says whether parts `i` and `j` (of different bodies, indices into
/// `parts.parts`) come closer than the clearance anywhere in the stroke, were they in one
/// layer; pinned pairs always do. The design gives the fixed coupler layers
/// (`[linkage.<fourbar>] layer`) and the room the fixing holes need; the layers of
/// [`Parts`] are the fallback.
pub fn solve(design: &Design, parts: &Parts, conflict: &dyn Fn(usize, usize) -> bool) -> Stack {
    solve_with(design, parts, conflict, true, true)
}

/// [`solve`], with the search's look-ahead and its bound on the plates on or off.
fn solve_with(
    design: &Design,
    parts: &Parts,
    conflict: &dyn Fn(usize, usize) -> bool,
    look_ahead: bool,
    bound: bool,
) -> Stack {
    let coupler_layers = design.linkage.layers_given;
    let rigids = rigids(parts);
    let n = parts.parts.len();
    let rigid_of: Vec<usize> =
        parts.parts.iter().map(|p| rigids.iter().position(|r| *r == p.rigid).unwrap_or(0)).collect();
    let base: Vec<Option<usize>> = rigids.iter().map(|r| base_of(parts, *r)).collect();
    // Search order: each chain body's bar, then its horns; the couplers last.
    let mut order = Vec::with_capacity(n);
    for (r, _) in rigids.iter().enumerate() {
        order.extend(base[r]);
        order.extend((0..n).filter(|&i| rigid_of[i] == r && Some(i) != base[r]));
    }
    let fixed: Vec<Option<i64>> = parts
        .parts
        .iter()
        .map(|p| match p.kind {
            PartKind::Coupler(f) => coupler_layers[f.index()],
            _ => None,
        })
        .collect();
    if n > 128 {
        // More parts than the solver's masks hold: the parts' own layers.
        return build(design, parts, &rigids, parts.parts.iter().map(|p| p.layer).collect(), false);
    }
    let anchors = pin_anchors(parts);
    let bit = |i: usize| 1u128 << i;
    let mask_of = |f: &dyn Fn(usize) -> bool| (0..n).filter(|&i| f(i)).fold(0u128, |m, i| m | bit(i));
    let parts_of: Vec<u128> = (0..rigids.len()).map(|r| mask_of(&|i| rigid_of[i] == r)).collect();
    let base_bit: Vec<u128> = base.iter().map(|b| b.map_or(0, bit)).collect();
    let on_pin: Vec<u128> = anchors.iter().map(|a| mask_of(&|i| parts.parts[i].pins.contains(a))).collect();
    // The bodies that can put a plate on each pin (a part of theirs, their bar among
    // them, holds it), and the parts the pin's check so depends on.
    let pin_rigids: Vec<Vec<usize>> =
        on_pin.iter().map(|&on| (0..rigids.len()).filter(|&r| parts_of[r] & on != 0).collect()).collect();
    let pin_deps: Vec<u128> =
        pin_rigids.iter().map(|rs| rs.iter().fold(0, |m, &r| m | parts_of[r])).collect();
    // A check is ready once every part that can put a plate on it is set; the look-ahead
    // watches each check with the parts it depends on.
    let pos = |i: usize| order.iter().position(|&o| o == i).unwrap_or(0);
    let last_of_rigid = |r: usize| (0..n).filter(|&i| rigid_of[i] == r).map(pos).max().unwrap_or(0);
    let mut ready: Vec<Vec<Check>> = vec![Vec::new(); n];
    let mut watched: Vec<(Check, u128)> = Vec::new();
    for (k, rs) in pin_rigids.iter().enumerate() {
        let at = rs.iter().map(|&r| last_of_rigid(r)).max().unwrap_or(0);
        ready[at].push(Check::Pin(k));
        watched.push((Check::Pin(k), pin_deps[k]));
    }
    for (r, rigid) in rigids.iter().enumerate() {
        if single_pin(parts, *rigid) {
            ready[last_of_rigid(r)].push(Check::Contiguous(r));
            watched.push((Check::Contiguous(r), parts_of[r]));
        }
    }
    let shares_pin = |i: usize, j: usize| parts.parts[i].pins.iter().any(|x| parts.parts[j].pins.contains(x));
    let clashes: Vec<u128> = (0..n).map(|i| mask_of(&|j| shares_pin(i, j) || conflict(i, j))).collect();
    let spacer_meets: Vec<u128> = (0..anchors.len()).map(|k| mask_of(&|m| conflict(n + k, m))).collect();
    let with_bar = |i: usize| bit(i) | base[rigid_of[i]].map_or(0, bit);
    let excludes: Vec<u128> = (0..n)
        .map(|i| {
            mask_of(&|j| {
                rigid_of[j] != rigid_of[i] && bits(with_bar(i)).any(|a| clashes[a] & with_bar(j) != 0)
            })
        })
        .collect();
    let fixed_bits = mask_of(&|i| fixed[i].is_some());
    let spacer_rigids: Vec<Vec<usize>> = spacer_meets
        .iter()
        .map(|&meets| (0..rigids.len()).filter(|&r| parts_of[r] & meets != 0).collect())
        .collect();
    let spacer_keeps_out: Vec<u128> =
        spacer_meets.iter().map(|&meets| mask_of(&|j| with_bar(j) & meets != 0)).collect();
    let spacer_clashes: Vec<u32> = (0..anchors.len())
        .map(|k| (0..anchors.len()).filter(|&j| j != k && conflict(n + k, n + j)).fold(0, |m, j| m | 1 << j))
        .collect();
    let mut solver = Solver {
        parts,
        conflict,
        order,
        rigid_of,
        rigids: rigids.clone(),
        base,
        fixed,
        ready,
        pin_deps,
        spacer_clashes,
        spacer_keeps_out,
        watched,
        anchors: anchors.clone(),
        pin_rigids,
        spacer_rigids,
        span: 1,
        layer: vec![None; n],
        best: None,
        nodes: 0,
        parts_of,
        base_bit,
        in_layer: [0; MAX_LAYERS],
        on_pin,
        clashes,
        spacer_meets,
        excludes,
        blocked: [0; MAX_LAYERS],
        set: 0,
        look_ahead,
        bound,
        fixed_bits,
    };
    for span in 1..=MAX_LAYERS as i64 {
        solver.span = span;
        solver.nodes = 0;
        solver.search(0);
        if solver.best.is_some() {
            break;
        }
    }
    match solver.best {
        Some((_, layers)) => {
            let zero = solver.base[0].map_or(0, |b| layers[b]);
            let layers: Vec<i64> = layers.iter().map(|l| l - zero).collect();
            build(design, parts, &rigids, layers, true)
        }
        None => build(design, parts, &rigids, parts.parts.iter().map(|p| p.layer).collect(), false),
    }
}

/// The plates and pins of a layer assignment.
fn build(design: &Design, parts: &Parts, rigids: &[Rigid], part_layers: Vec<i64>, solved: bool) -> Stack {
    let mut plates = Vec::new();
    for &r in rigids {
        let base = base_of(parts, r);
        let mut layers: Vec<i64> =
            (0..parts.parts.len()).filter(|&i| parts.parts[i].rigid == r).map(|i| part_layers[i]).collect();
        layers.sort_unstable();
        layers.dedup();
        let fixings = fixings(design, parts, r, layers.len());
        for l in layers {
            let mut members: Vec<usize> = base.into_iter().collect();
            members.extend(
                (0..parts.parts.len())
                    .filter(|&i| parts.parts[i].rigid == r && part_layers[i] == l && Some(i) != base),
            );
            plates.push(Plate {
                name: format!("{}.{}", plate_stem(r), layer_label(l)),
                rigid: r,
                layer: l,
                members,
                fixings: fixings.clone(),
            });
        }
    }
    let mut pins: Vec<PinStack> = Vec::new();
    for (k, pl) in plates.iter().enumerate() {
        let mut names: Vec<(String, Option<Anchor>)> = Vec::new();
        for &m in &pl.members {
            for a in &parts.parts[m].pins {
                if let Some(h) = a.hole_name() {
                    names.push((h, Some(*a)));
                }
            }
        }
        names.extend(pl.fixings.iter().map(|f| (f.name.clone(), None)));
        let mut seen: Vec<String> = Vec::new();
        for (name, anchor) in names {
            if seen.contains(&name) {
                continue;
            }
            seen.push(name.clone());
            match pins.iter_mut().find(|p| p.name == name) {
                Some(p) if !p.plates.contains(&k) => p.plates.push(k),
                Some(_) => {}
                None => pins.push(PinStack {
                    name,
                    plates: vec![k],
                    turning: anchor.is_some(),
                    anchor,
                    spacers: Vec::new(),
                }),
            }
        }
    }
    for p in &mut pins {
        p.plates.sort_by_key(|&k| plates[k].layer);
        let l: Vec<i64> = p.plates.iter().map(|&k| plates[k].layer).collect();
        p.spacers = gaps(&l);
    }
    Stack { part_layers, plates, pins, solved }
}

/// The fixing holes of a rigid body's plates, where they keep [`fixing_spacing_m`] from
/// every other hole: the body bracket's two mounting holes (a third and two thirds of the
/// way from the hip to the Cg), and the toe's rivet (at its tip, else at the heel) when it
/// has more than one plate.
fn fixings(design: &Design, parts: &Parts, r: Rigid, plates: usize) -> Vec<Fixing> {
    if base_of(parts, r).is_none() {
        return Vec::new();
    }
    let room = fixing_spacing_m(design);
    let s = &design.segments;
    match r {
        Rigid::Body => [1.0 / 3.0, 2.0 / 3.0]
            .into_iter()
            .filter(|_| s.hip_cg_m / 3.0 >= room)
            .enumerate()
            .map(|(k, at)| Fixing {
                name: format!("body fix {}", k + 1),
                from: Anchor::Hip,
                to: Anchor::Cg,
                at,
            })
            .collect(),
        Rigid::Toe if plates > 1 => {
            let ends = [(Anchor::ToeTip, s.toe_m), (Anchor::Heel, s.heel_m)];
            let end = ends.into_iter().find(|(_, d)| *d >= room);
            end.map(|(to, _)| Fixing { name: "toe fix".into(), from: Anchor::Tmt, to, at: 1.0 })
                .into_iter()
                .collect()
        }
        _ => Vec::new(),
    }
}

/// Least centre distance of a fixing hole from another hole: a link width plus a pin
/// diameter, so that a full wall stands between them, m.
pub fn fixing_spacing_m(design: &Design) -> f64 {
    design.fabrication.link_width_m + design.fabrication.pin_diameter_m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rook's design and parts.
    fn rook() -> (Design, Parts) {
        let text = crate::templates::template("rook").expect("the rook template");
        let design = Design::from_toml_str(text, "rook.toml").expect("the rook");
        let an = crate::pipeline::analyse(&design, &crate::pipeline::Options::default()).expect("its leg");
        let parts = Parts::for_linkage(&design, an.linkage.link_lengths());
        (design, parts)
    }

    #[test]
    fn the_look_ahead_and_the_bound_find_the_stack_the_plain_search_finds() {
        // The look-ahead only prunes branches no stack completes, and the bound only
        // branches no better stack completes, so on any clash relation they give the
        // stack of the plain depth-first search (the checks alone, every rule checked
        // again on the complete assignment, a branch ended only by the plates it has):
        // 24 random relations on the rook's 14 parts and 10 spacers, from sparse (a stack
        // of 3 layers) to dense (none within 9 layers), each solved with both, with the
        // look-ahead alone, and plain.
        let (design, parts) = rook();
        let n = parts.parts.len() + pin_anchors(&parts).len();
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            // xorshift64*
            seed ^= seed >> 12;
            seed ^= seed << 25;
            seed ^= seed >> 27;
            (seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut solved, mut unsolved) = (0, 0);
        for case in 0..24 {
            let density = 0.08 + 0.24 * (case % 6) as f64 / 5.0;
            let mut pairs = vec![false; n * n];
            for i in 0..n {
                for j in 0..i {
                    let c = next() < density;
                    pairs[i * n + j] = c;
                    pairs[j * n + i] = c;
                }
            }
            let conflict = |i: usize, j: usize| pairs[i * n + j];
            let with = solve_with(&design, &parts, &conflict, true, true);
            let ahead = solve_with(&design, &parts, &conflict, true, false);
            let plain = solve_with(&design, &parts, &conflict, false, false);
            assert_eq!(with, plain, "case {case} (density {density})");
            assert_eq!(ahead, plain, "case {case} (density {density}), the look-ahead alone");
            if with.solved { solved += 1 } else { unsolved += 1 }
        }
        // Both kinds of case are among them.
        assert!(solved > 0 && unsolved > 0, "{solved} solved, {unsolved} not");
    }
}

//! The whole job on one design: synthesis of the three four-bars, then verification.
//!
//! Entry point: [`analyse`]. The exporters and the report read the [`Analysis`].

use crate::design::Design;
use crate::linkage::{FourBarName, LegLinkage};
use crate::synthesis::{Limits, Outcome, SearchSettings, Synthesised, synthesise};
use crate::verify::{DEFAULT_SAMPLES, Verification, verify};

/// How the job runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Search settings for each four-bar.
    pub search: SearchSettings,
    /// Hip samples of the verification.
    pub samples: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options { search: SearchSettings::default(), samples: DEFAULT_SAMPLES }
    }
}

/// Why the job could not produce a linkage at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PipelineError {
    /// The construction is degenerate for every choice (no candidate could be built).
    #[error("{0} four-bar: no candidate could be constructed (degenerate task)")]
    NoCandidate(&'static str),
}

/// Everything the job found.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The design.
    pub design: Design,
    /// The synthesised leg.
    pub linkage: LegLinkage,
    /// The search outcome of each four-bar.
    pub outcomes: Vec<Outcome>,
    /// Verification against the gear model.
    pub verification: Verification,
}

impl Analysis {
    /// Whether every check passed.
    pub fn passed(&self) -> bool {
        self.failures().is_empty()
    }

    /// Every broken bound, in words.
    pub fn failures(&self) -> Vec<String> {
        let mut f = Vec::new();
        for (o, fb) in self.outcomes.iter().zip(FourBarName::ALL) {
            if !o.feasible {
                f.push(format!(
                    "{} four-bar: the search found no candidate that meets every limit",
                    fb.name()
                ));
            }
        }
        f.extend(self.verification.failures.iter().cloned());
        f
    }
}

/// The synthesis limits of one four-bar of a design.
pub fn limits(design: &Design, fb: FourBarName) -> Limits {
    Limits {
        min_link_m: 3.0 * design.fabrication.pin_diameter_m,
        max_link_m: design.linkage.max_link_ratio * fb.ground_length_m(&design.segments),
        min_transmission_rad: design.linkage.min_transmission_rad,
    }
}

/// Synthesises and verifies a design.
pub fn analyse(design: &Design, opts: &Options) -> Result<Analysis, PipelineError> {
    let mut outcomes = Vec::with_capacity(3);
    for fb in FourBarName::ALL {
        let task = fb.task(&design.segments, &design.gear);
        let o = synthesise(&task, &limits(design, fb), &opts.search, &|_: &Synthesised| 0.0)
            .ok_or(PipelineError::NoCandidate(fb.name()))?;
        outcomes.push(o);
    }
    let linkage = LegLinkage {
        segments: design.segments,
        gear: design.gear,
        fourbars: [outcomes[0].best, outcomes[1].best, outcomes[2].best],
    };
    let verification = verify(design, &linkage, opts.samples);
    Ok(Analysis { design: design.clone(), linkage, outcomes, verification })
}

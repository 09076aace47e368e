//! Film stacks in summary.json (optics/film.rs, transport/films.rs): the
//! flux each stack passes (the usable light), sends back toward its face and
//! absorbs per film; the recycling figures; and the polarization of the
//! light entering its analysed film (the rear polarizer). Ratios and the
//! Stokes figures are jackknifed over batches (tally/resample.rs), so their
//! SEs come from the batches' spread like every flux's.

use serde::{Deserialize, Serialize};

use crate::optics::film::FilmStack;
use crate::run::RunResult;
use crate::tally::layout::UNITS;
use crate::tally::resample::over_batches;
use crate::tally::{Estimate, StackFlow, Unit};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StackSummary {
    /// The face under the stack ("guide.+z").
    pub face: String,
    /// The films from the face outward.
    pub films: Vec<String>,
    /// Every entry into the stack from its face (light crossing it again
    /// after being sent back counts again).
    pub entered_w: Estimate,
    /// Out of the top: the usable light.
    pub usable_w: Estimate,
    pub usable_lm: Estimate,
    /// Out of the top on the ray's first visit (never sent back).
    pub first_pass_w: Estimate,
    /// Sent back down toward the face: each time, and for the first time
    /// in a ray's life.
    pub returned_w: Estimate,
    pub returned_first_w: Estimate,
    /// Out of the top after having been sent back at least once.
    pub recycled_usable_w: Estimate,
    /// recycled_usable / returned_first: of the flux the stack sent back,
    /// the part that came back out usable.
    pub recycled_fraction: Estimate,
    /// usable / first_pass: how much recycling adds to what passes at once.
    pub recycling_gain: Estimate,
    /// Absorbed in each film (W), in film order.
    pub absorbed_w: Vec<Estimate>,
    /// Arriving from the ambient above.
    pub from_above_w: Estimate,
    /// The light entering the analysed film from below (absent without an
    /// absorbing polarizer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rear_polarizer: Option<RearPolarizer>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RearPolarizer {
    /// Its index in `films`.
    pub film: usize,
    pub entering_w: Estimate,
    /// What it passes of what enters it from below.
    pub passed_fraction: Estimate,
    /// √(Q² + U²)/I of the flux-weighted Stokes vector, each ray's referred
    /// to the film's pass axis projected ⊥ its direction (the frame the
    /// polarizer acts in), and the mean polarization's direction in the face
    /// plane, degrees from the face's u axis toward v (the film's axis_deg
    /// when the light is polarized along its axis); null when the run traced
    /// no Stokes vectors.
    pub dolp: Option<Estimate>,
    pub angle_deg: Option<Estimate>,
}

/// One summary per film stack, in the scene's order.
pub fn stack_summaries(stacks: &[FilmStack], r: &RunResult) -> Vec<StackSummary> {
    stacks
        .iter()
        .enumerate()
        .map(|(k, st)| {
            let stride = r.layout.stack_stride(k);
            let n = st.films.len();
            let at = move |v: &[f64], u: Unit, f: StackFlow| v[u as usize * stride + f as usize];
            let batches = &r.stack_batches[k];
            // One figure of a batch's block, jackknifed.
            let one = |f: &dyn Fn(&[f64]) -> f64| -> Estimate {
                over_batches(batches, |v| vec![f(v)], None).raw(0)
            };
            let sum = |f: StackFlow| one(&|v| at(v, Unit::W, f));
            let ratio = |num: &dyn Fn(&[f64]) -> f64, den: &dyn Fn(&[f64]) -> f64| {
                one(&|v| {
                    let d = den(v);
                    if d > 0.0 { num(v) / d } else { f64::NAN }
                })
            };
            let top = |v: &[f64]| at(v, Unit::W, StackFlow::Top);
            let recycled = |v: &[f64]| at(v, Unit::W, StackFlow::TopRecycled);
            let first = |v: &[f64]| top(v) - recycled(v);
            let rear = st.analysed.map(|film| {
                let axis_deg = st.films[film].polarizer().map_or(0.0, |s| s.axis_deg);
                let entering = |v: &[f64]| at(v, Unit::W, StackFlow::Analysed);
                let stokes = |v: &[f64], c: usize| v[UNITS * stride + c];
                let polarized = r.plan.polarization.is_stokes();
                let pol = over_batches(
                    batches,
                    |v| {
                        let i = entering(v);
                        let (q, u) = (stokes(v, 0), stokes(v, 1));
                        if i > 0.0 {
                            // The frame's e⊥ = e∥ × d is −(toward v) for
                            // light going up: the angle toward v is −½ atan2(U, Q).
                            vec![
                                (q * q + u * u).sqrt() / i,
                                axis_deg - 0.5 * u.atan2(q).to_degrees(),
                            ]
                        } else {
                            vec![f64::NAN; 2]
                        }
                    },
                    None,
                );
                RearPolarizer {
                    film,
                    entering_w: one(&entering),
                    passed_fraction: ratio(
                        &|v| at(v, Unit::W, StackFlow::AnalysedPassed),
                        &entering,
                    ),
                    dolp: polarized.then(|| pol.raw(0)),
                    angle_deg: polarized.then(|| pol.raw(1)),
                }
            });
            StackSummary {
                face: st.face_name.clone(),
                films: st.films.iter().map(|f| f.describe()).collect(),
                entered_w: sum(StackFlow::Entered),
                usable_w: sum(StackFlow::Top),
                usable_lm: one(&|v| at(v, Unit::Lm, StackFlow::Top)),
                first_pass_w: one(&first),
                returned_w: sum(StackFlow::Returned),
                returned_first_w: sum(StackFlow::ReturnedFirst),
                recycled_usable_w: sum(StackFlow::TopRecycled),
                recycled_fraction: ratio(&recycled, &|v| at(v, Unit::W, StackFlow::ReturnedFirst)),
                recycling_gain: ratio(&top, &first),
                // A film's absorption (W) follows the flows in the block.
                absorbed_w: (0..n).map(|f| one(&|v| v[StackFlow::COUNT + f])).collect(),
                from_above_w: sum(StackFlow::FromAbove),
                rear_polarizer: rear,
            }
        })
        .collect()
}

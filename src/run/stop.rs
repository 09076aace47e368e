//! When an open-ended run stops: a time limit, or a target relative error
//! on the efficiency or on a map (the mean relative SE over its lit cells),
//! checked between chunks of batches once enough batches are in.

use std::time::Instant;

use crate::plan::{MapError, RunOptions, Target, TargetOutput};
use crate::stats::sample_points::{min_over_max, sample_cells};
use crate::tally::map::MapGeom;
use crate::tally::resample::over_batches;
use crate::tally::{BatchStats, Layout, Unit};

/// Batches before a target error is trusted. An SE estimated from b batch
/// means is itself noisy: (error/SE)² then averages (b − 1)/(b − 3), not 1
/// (Student's t with b − 1 degrees of freedom) — 1.29 at 10 batches, where
/// the SE is ±24 %, and 1.12 at 20 (±16 %), which an error bar that holds
/// (χ² per cell ≤ 1.2 against an independent reference) needs.
pub const MIN_BATCHES_FOR_TARGET: u32 = 20;

/// The jackknife relative SE of the 9-point uniformity of a map's batches
/// (NaN where the points are dark).
fn nine_point_rel_err(batches: &[Vec<f64>], nu: usize, nv: usize) -> f64 {
    let cells = sample_cells(9, nu, nv);
    let points: Vec<Vec<f64>> = batches
        .iter()
        .map(|b| cells.iter().map(|&c| b[c]).collect())
        .collect();
    let r = over_batches(&points, |p| vec![min_over_max(p.iter().copied())], None);
    let e = r.raw(0);
    if e.mean > 0.0 {
        e.std_err / e.mean
    } else {
        f64::NAN
    }
}

/// The relative standard error a target is on (NaN: it has none, the
/// output being zero): map `map`'s figure by `rule`, or the efficiency's.
/// What a run stops on, and what the bench reports as reached.
pub fn target_error(
    layout: &Layout,
    maps: &[MapGeom],
    stats: &BatchStats,
    map_batches: &[Vec<Vec<f64>>],
    map: Option<usize>,
    rule: MapError,
) -> f64 {
    match map {
        Some(m) if rule == MapError::NinePoint => {
            let [nu, nv] = maps[m].cells;
            nine_point_rel_err(&map_batches[m], nu, nv)
        }
        Some(m) => {
            let g = &maps[m];
            let e = g.estimators.primary();
            let cells = g.cells[0] * g.cells[1];
            let lit: Vec<_> = (0..cells)
                .map(|c| stats.get(layout.map(m, e, Unit::Lm, c)))
                .filter(|x| x.mean > 0.0)
                .collect();
            if lit.is_empty() {
                return f64::NAN; // every cell dark: no relative error exists
            }
            match rule {
                MapError::Map => {
                    let n = cells as f64;
                    let se2 = lit.iter().map(|x| x.std_err * x.std_err).sum::<f64>() / n;
                    let mean = lit.iter().map(|x| x.mean).sum::<f64>() / n;
                    se2.sqrt() / mean
                }
                MapError::Cells => lit.iter().map(|x| x.std_err / x.mean).fold(0.0, f64::max),
                MapError::NinePoint => unreachable!("resolved above"),
            }
        }
        None => {
            let x = stats.get(layout.efficiency(Unit::W));
            if x.mean > 0.0 {
                x.std_err / x.mean
            } else {
                f64::NAN // zero efficiency: no relative error exists
            }
        }
    }
}

/// A run's stop rules, resolved against its maps.
pub struct StopRules<'a> {
    target: Option<(&'a Target, Option<usize>)>,
    time_limit_s: Option<f64>,
    maps: &'a [MapGeom],
    layout: &'a Layout,
}

impl<'a> StopRules<'a> {
    /// The rules of `opts`; an error if the target names no map or camera of
    /// the run, or the efficiency of a device without an emitting face.
    pub fn new(
        opts: &'a RunOptions,
        maps: &'a [MapGeom],
        layout: &'a Layout,
        has_emitting_face: bool,
    ) -> Result<StopRules<'a>, crate::Error> {
        let target = match &opts.target {
            None => None,
            Some(t) => Some((
                t,
                match &t.output {
                    TargetOutput::Map { name, .. } => {
                        Some(maps.iter().position(|g| &g.name == name).ok_or_else(|| {
                            crate::Error::option(
                                "--target",
                                format!("no luminance map or camera named {name:?}"),
                            )
                        })?)
                    }
                    TargetOutput::Efficiency if !has_emitting_face => {
                        return Err(crate::Error::option(
                            "--target efficiency",
                            "the device names no emitting_face",
                        ));
                    }
                    TargetOutput::Efficiency => None,
                },
            )),
        };
        Ok(StopRules {
            target,
            time_limit_s: opts.time_limit_s,
            maps,
            layout,
        })
    }

    /// Why the run stops after `batches` batches, if it does.
    pub fn check(
        &self,
        stats: &BatchStats,
        map_batches: &[Vec<Vec<f64>>],
        batches: u32,
        start: &Instant,
    ) -> Option<String> {
        if let Some((t, map)) = self.target {
            if batches >= MIN_BATCHES_FOR_TARGET {
                let rule = match &t.output {
                    TargetOutput::Map { rule, .. } => *rule,
                    TargetOutput::Efficiency => MapError::Map,
                };
                let a = target_error(self.layout, self.maps, stats, map_batches, map, rule);
                if a.is_nan() {
                    return Some(format!(
                        "target error undefined: {} is zero after {batches} batches, so it has no relative error",
                        match &t.output {
                            TargetOutput::Map { name, .. } => format!("every cell of map {name:?}"),
                            TargetOutput::Efficiency => "the efficiency".to_string(),
                        }
                    ));
                }
                if a <= t.rel_error {
                    return Some(format!("target error: {a:.4} ≤ {}", t.rel_error));
                }
            }
        }
        if let Some(limit) = self.time_limit_s {
            if start.elapsed().as_secs_f64() >= limit && batches >= 2 {
                return Some(format!(
                    "time: {:.1} s ≥ {limit} s",
                    start.elapsed().as_secs_f64()
                ));
            }
        }
        None
    }
}

//! The pilot of a `--target-error` run on a map: the queries per cell per
//! batch chosen from the run itself, not from a default.
//!
//! A batch's estimate of a cell is the mean over its Q backward queries of
//! what the batch's N forward photons deposit at each. Its variance splits
//! into the spread between queries (where in the cell a query starts, which
//! path it takes: ∝ 1/Q) and the photons' noise seen through the cell's
//! kernels (∝ 1/N, not reduced by more queries):
//!
//!   V(Q) = a/Q + b,    T(Q) = t0 + t1·Q
//!
//! T the batch's work: the forward segments and everything else the batch
//! does (t0), and per query the backward path and the deposits it draws
//! (t1). The efficiency 1/(V·T) is highest at Q* = √(a·t0 / (b·t1)) — the
//! classic optimum of a two-stage sample (Cochran, Sampling Techniques, 3rd
//! ed., §10.6, eq. 10.12 with m the queries and the photons the first stage).
//!
//! Two trials of `PILOT_BATCHES` batches at Q_a (the default) and Q_b = 4·Q_a
//! give a and b from the cells' batch spread (per the target's rule: the
//! map's RMS, every cell's own, or the 9 points'), and t0, t1 from the work
//! they did. The kernels shrink over a run (progressive radius), and each
//! query's photon noise — part of a — grows as they do, so the trials are
//! made at the radius of the run's middle batch, from the run length a
//! first look at Q_a (batches 0..8) predicts for the target. Work is counted, not timed — segments, deposits and backward
//! paths at fixed costs per unit measured on this machine — so the choice,
//! and with it every output, is the same for the same seed on any thread
//! count and any load. Both trials share the forward photons (the same
//! streams), so their difference is mostly the queries'. The pilot's batches
//! are drawn from their own streams and are not in the result: the run
//! proper starts at batch 0 with Q*, so it is an ordinary run of the chosen
//! parameter and its mean and error bar are those of any run (tests/pilot.rs
//! checks the mean against a plain run).

use rayon::prelude::*;

use super::{MapError, RunOptions, TargetOutput};
use crate::device::Device;
use crate::plan::{Pilot, PilotTrial, Plan, map_lines};
use crate::sampling::rng::splitmix64;
use crate::scene::Scene;
use crate::stats::sample_points::sample_cells;
use crate::tally::map::MapGeom;
use crate::tally::{Estimator, Unit};
use crate::transport::window::{FIRST_LOOK_FLOOR, MAX_SPLIT, MIN_CENTRE, WeightWindow};
use crate::transport::{Counters, Forward, trace_batch};

/// Batches per trial: 8 give the 9 points' variance to about ±20 % (63
/// degrees of freedom), a map's to a few per cent.
pub const PILOT_BATCHES: u32 = 8;

/// The second trial's queries over the first's.
pub const TRIAL_RATIO: u32 = 4;

/// Thread ns per unit of work, fitted to one-thread runs of the benchmark
/// slab (point, beam, ray at σ_s 0.03 and 0.3, 4 and 16 queries) and the
/// edge-lit panel (2, 8, 32 queries) on the workplace's 2-core x86-64
/// machine: a forward segment 89–93 ns (with its candidate search), 310 ns
/// where point–beam traverses the query BVH along it; a deposit 87–145 ns;
/// a backward path 0.5–2.4 µs. Only the ratios enter Q*, as a square root:
/// a cost off by 1.5× moves Q* by 1.22× and the efficiency by under 2 %.
pub const NS_PER_SEGMENT: f64 = 90.0;
pub const NS_PER_BEAM_SEGMENT: f64 = 310.0;
pub const NS_PER_DEPOSIT: f64 = 120.0;
pub const NS_PER_BACKWARD_PATH: f64 = 1500.0;

/// At most this many backward paths per batch for the tuned observer (its
/// query records are held per batch and thread: about 180 MB at 184 bytes).
pub const MAX_PATHS_PER_BATCH: u64 = 1_000_000;

/// Most queries per cell the pilot may choose, over the default.
pub const MAX_OVER_DEFAULT: u32 = 64;

/// The per-batch model of one trial pair and the queries it picks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// V(Q) = a/Q + b.
    pub a: f64,
    pub b: f64,
    /// T(Q) = t0 + t1·Q.
    pub t0: f64,
    pub t1: f64,
    pub queries: u32,
    /// Modelled efficiency at `queries` over that at the first trial's.
    pub gain: f64,
    pub why: &'static str,
}

/// The model through trials (q_a, v_a, t_a) and (q_b, v_b, t_b), q_a < q_b,
/// and its best Q in [1, q_max]. Where the queries do not measurably lower
/// the variance (a ≤ 0) the first trial's Q is kept; where the photons'
/// share is not measurable (b ≤ 0) Q goes to q_max.
pub fn fit(q_a: u32, v_a: f64, t_a: f64, q_b: u32, v_b: f64, t_b: f64, q_max: u32) -> Fit {
    let (qa, qb) = (f64::from(q_a), f64::from(q_b));
    let t1 = ((t_b - t_a) / (qb - qa)).max(1e-6 * t_a / qa);
    let t0 = (t_a - t1 * qa).max(0.02 * t_a);
    let a = (v_a - v_b) / (1.0 / qa - 1.0 / qb);
    let b = v_a - a / qa;
    let eff = |q: f64, a: f64, b: f64| 1.0 / ((a / q + b) * (t0 + t1 * q));
    let (q, why) = if !(a > 0.0) || !v_a.is_finite() || !v_b.is_finite() {
        (
            q_a,
            "more queries did not lower the variance measurably: kept",
        )
    } else if !(b > 0.0) {
        (
            q_max,
            "the variance fell as fast as 1/Q: the photons' share is not measurable, so the most allowed",
        )
    } else {
        let best = (a * t0 / (b * t1)).sqrt();
        let q = best.round().clamp(1.0, f64::from(q_max)) as u32;
        (q, "Q* = √(a·t0 / (b·t1))")
    };
    let (a_m, b_m) = if a > 0.0 && b > 0.0 {
        (a, b)
    } else {
        (a.max(0.0), b.max(0.0))
    };
    let gain = eff(f64::from(q), a_m, b_m) / eff(qa, a_m, b_m);
    Fit {
        a,
        b,
        t0,
        t1,
        queries: q,
        gain: if gain.is_finite() { gain } else { 1.0 },
        why,
    }
}

/// The target figure's relative variance per batch from a trial's batches of
/// the map's cells, with cell means `mean` (both trials pooled): the map's
/// RMS (Σ var / n over the mean cell²), the lit cells' mean relative
/// variance (the per-cell target's), or the 9 points'.
pub fn relative_variance(
    batches: &[Vec<f64>],
    mean: &[f64],
    rule: MapError,
    cells: [usize; 2],
) -> f64 {
    let k = batches.len() as f64;
    let var = |c: usize| {
        let m = batches.iter().map(|b| b[c]).sum::<f64>() / k;
        batches.iter().map(|b| (b[c] - m).powi(2)).sum::<f64>() / (k - 1.0)
    };
    let relative = |cs: &mut dyn Iterator<Item = usize>| {
        let (mut s, mut n) = (0.0, 0usize);
        for c in cs.filter(|&c| mean[c] > 0.0) {
            s += var(c) / (mean[c] * mean[c]);
            n += 1;
        }
        if n == 0 { f64::NAN } else { s / n as f64 }
    };
    let n = mean.len();
    match rule {
        MapError::Map => {
            let mean_cell = mean.iter().sum::<f64>() / n as f64;
            (0..n).map(var).sum::<f64>() / n as f64 / (mean_cell * mean_cell)
        }
        MapError::Cells => relative(&mut (0..n)),
        MapError::NinePoint => relative(&mut sample_cells(9, cells[0], cells[1]).into_iter()),
    }
}

/// Each cell's mean over the trials' batches.
fn cell_means(trials: &[&Vec<Vec<f64>>], cells: usize) -> Vec<f64> {
    let n: usize = trials.iter().map(|t| t.len()).sum();
    (0..cells)
        .map(|k| {
            trials
                .iter()
                .flat_map(|t| t.iter())
                .map(|b| b[k])
                .sum::<f64>()
                / n as f64
        })
        .collect()
}

/// The target's map and rule, for a `--target-error` on a map or camera.
fn target_map(plan: &Plan, opts: &RunOptions) -> Option<(usize, MapError)> {
    let t = opts.target.as_ref()?;
    let TargetOutput::Map { name, rule } = &t.output else {
        return None;
    };
    let m = plan.run.maps.iter().position(|g| &g.name == name)?;
    Some((m, *rule))
}

/// The pilot's batches: its own streams, the device's batch size.
struct Trials<'a> {
    scene: &'a Scene,
    device: &'a Device,
    pool: rayon::ThreadPool,
    seed: u64,
    batch_rays: u64,
}

impl Trials<'_> {
    /// `PILOT_BATCHES` batches from batch `first` with the target map at `q`
    /// queries (and the plan's window): the map's cells per batch (the
    /// primary estimator, lm) and the modelled work per batch.
    fn run(&self, plan: &Plan, m: usize, q: u32, first: u64) -> (Vec<Vec<f64>>, f64) {
        let sim = &self.device.simulation;
        let mut maps = plan.run.maps.clone();
        maps[m].queries = q;
        let mut fwd = Forward::new(
            self.scene,
            &plan.run.layout,
            &plan.run.far_fields,
            &maps,
            &plan.run.illuminance,
            sim.max_events,
            sim.absorption,
            plan.polarized(),
        );
        fwd.window = plan.run.window.clone();
        let runs: Vec<(Vec<f64>, Counters)> = self.pool.install(|| {
            (0..PILOT_BATCHES)
                .into_par_iter()
                .map(|b| trace_batch(&fwd, self.seed, first + u64::from(b), self.batch_rays))
                .collect()
        });
        let g = &maps[m];
        let primary = g.estimators.primary();
        let cells = g.cells[0] * g.cells[1];
        let mut c = Counters::default();
        let batches = runs
            .iter()
            .map(|(v, counters)| {
                c.add(counters);
                (0..cells)
                    .map(|k| v[plan.run.layout.map(m, primary, Unit::Lm, k)])
                    .collect()
            })
            .collect();
        (batches, work_s(&c, &maps, PILOT_BATCHES))
    }
}

/// Modelled thread seconds of a trial's batches, per batch.
fn work_s(c: &Counters, maps: &[MapGeom], batches: u32) -> f64 {
    let beam = maps.iter().any(|g| g.estimators.beam);
    let seg = if beam {
        NS_PER_BEAM_SEGMENT
    } else {
        NS_PER_SEGMENT
    };
    (seg * c.segments as f64
        + NS_PER_DEPOSIT * c.deposits as f64
        + NS_PER_BACKWARD_PATH * c.backward_paths as f64)
        * 1e-9
        / f64::from(batches)
}

/// Run the pilot where one is wanted — a weight window for a per-cell
/// target on a face map, the queries per cell where the file left them to
/// the run — and record the choices in the plan.
pub fn tune(
    device: &Device,
    scene: &Scene,
    opts: &RunOptions,
    plan: &mut Plan,
) -> Result<(), crate::Error> {
    let Some((m, rule)) = target_map(plan, opts) else {
        return Ok(());
    };
    let g = &plan.run.maps[m];
    let window_wanted = rule == MapError::Cells && g.face_grid().is_some();
    let queries_wanted = g.estimators.needs_queries() && !g.queries_given;
    if !window_wanted && !queries_wanted {
        return Ok(());
    }
    let sim = &device.simulation;
    let trials = Trials {
        scene,
        device,
        pool: rayon::ThreadPoolBuilder::new()
            .num_threads(plan.run.threads)
            .build()
            .map_err(|source| crate::Error::Threads {
                threads: plan.run.threads,
                source,
            })?,
        // Streams of their own: the pilot shares none with the run proper.
        seed: splitmix64(plan.run.seed ^ 0x7069_6c6f_7420_7275),
        batch_rays: crate::plan::schedule::batch_size(sim),
    };
    if window_wanted {
        set_window(&trials, plan, m, opts.progress);
    }
    if queries_wanted {
        tune_queries(&trials, plan, m, rule, opts);
    }
    Ok(())
}

/// A per-cell target: the weight window from two looks at the map, each of
/// `PILOT_BATCHES` batches at the device's queries. A plain first look
/// knows the bright cells; its dim ones, thousands of times dimmer at high
/// concentration, saw a few photons each, so its window is floored at
/// `FIRST_LOOK_FLOOR`. A second look through that window sees every cell
/// with about as many photons as the brightest (down to the floor), and the
/// run's window is set from it, floored only at `MIN_CENTRE` — the
/// iterated window generation of deep-penetration codes (Booth 1983).
fn set_window(trials: &Trials, plan: &mut Plan, m: usize, progress: bool) {
    let start = std::time::Instant::now();
    let g = &plan.run.maps[m];
    let Some(f) = g.face_grid() else {
        return;
    };
    if progress {
        eprintln!(
            "pilot: map {}: 2 × {PILOT_BATCHES} batches for a weight window",
            g.name
        );
    }
    let cells = g.cells[0] * g.cells[1];
    let region = trials.scene.bodies[f.body].region;
    let window = |l: &[f64], floor: f64| {
        WeightWindow::from_map(region, f.origin, f.u, f.v, g.cells, l, floor)
    };
    let (plain, _) = trials.run(plan, m, g.queries, 0);
    let Some(first) = window(&cell_means(&[&plain], cells), FIRST_LOOK_FLOOR) else {
        return;
    };
    let saved = plan.run.window.replace(first);
    let (windowed, _) = trials.run(plan, m, g.queries, u64::from(PILOT_BATCHES));
    plan.run.window = saved;
    let Some(w) = window(&cell_means(&[&windowed], cells), MIN_CENTRE) else {
        return;
    };
    let floored = w.centre.iter().filter(|&&r| r <= MIN_CENTRE).count();
    let dimmest = w.centre.iter().copied().fold(1.0, f64::min);
    plan.weight_window = Some(format!(
        "map {}: forward photons in {} split where its cells are dim and rouletted where bright, about w₀·L_cell/L_max from 2 × {PILOT_BATCHES} pilot batches (a plain look, then one through its window; dimmest cell {dimmest:.2e} of the brightest{}; ≤ {MAX_SPLIT} copies a split); every tally's expectation is kept ({:.1} s)",
        g.name,
        trials.scene.bodies[f.body].name,
        if floored > 0 {
            format!(", {floored} cells at the floor {MIN_CENTRE:e}")
        } else {
            String::new()
        },
        start.elapsed().as_secs_f64()
    ));
    plan.run.window = Some(w);
}

/// The queries per cell: two trials, the model, Q*.
fn tune_queries(trials: &Trials, plan: &mut Plan, m: usize, rule: MapError, opts: &RunOptions) {
    let start = std::time::Instant::now();
    let g = &plan.run.maps[m];
    let cells = g.cells[0] * g.cells[1];
    let q_a = g.queries;
    let q_b = q_a * TRIAL_RATIO;
    let q_max = (q_a * MAX_OVER_DEFAULT)
        .min((MAX_PATHS_PER_BATCH / cells as u64).clamp(1, u64::from(u32::MAX)) as u32)
        .max(q_a);
    if opts.progress {
        eprintln!(
            "pilot: map {}: {PILOT_BATCHES} batches each at {q_a} and {q_b} queries per cell",
            g.name
        );
    }
    let primary = g.estimators.primary();
    let trial = |q: u32, first: u64| trials.run(plan, m, q, first);
    // The kernels shrink over a run's batches (progressive radius), and with
    // them each query's photon noise grows, a share of a: the trials are
    // made at the radius of the run's middle, from the batches a first look
    // at the default says the target needs.
    let (b0, t0) = trial(q_a, 0);
    let mean0 = cell_means(&[&b0], cells);
    let rel_error = opts.target.as_ref().map_or(1.0, |t| t.rel_error);
    let figure_cells = if rule == MapError::NinePoint {
        2.0
    } else {
        1.0
    };
    let needed =
        figure_cells * relative_variance(&b0, &mean0, rule, g.cells) / (rel_error * rel_error);
    let middle = if needed.is_finite() {
        (0.5 * needed).clamp(
            0.0,
            f64::from(crate::plan::schedule::MAX_OPEN_BATCHES) / 2.0,
        ) as u64
    } else {
        0
    };
    let ((ba, ta), first) = if middle < u64::from(2 * PILOT_BATCHES) {
        ((b0, t0), 0)
    } else {
        (trial(q_a, middle), middle)
    };
    let (bb, tb) = trial(q_b, first);
    let mean = cell_means(&[&ba, &bb], cells);
    let va = relative_variance(&ba, &mean, rule, g.cells);
    let vb = relative_variance(&bb, &mean, rule, g.cells);
    let f = fit(q_a, va, ta, q_b, vb, tb, q_max);
    let rule_name = rule.name();
    let why = format!(
        "map {}: {} queries per cell per batch (default {q_a}; {} with {PILOT_BATCHES} batches each at {q_a} and {q_b} from batch {first}: relative variance per batch {:.3e} and {:.3e} of the {rule_name} figure, modelled work {:.3} and {:.3} s; a/Q + b with a = {:.3e}, b = {:.3e}, t0 + t1·Q with t0 = {:.3} s, t1 = {:.4} s; {}; modelled efficiency {:.2}× the default's); the pilot's batches are not in the result",
        g.name,
        f.queries,
        if primary == Estimator::Column {
            "column"
        } else {
            primary.name()
        },
        va,
        vb,
        ta,
        tb,
        f.a,
        f.b,
        f.t0,
        f.t1,
        f.why,
        f.gain
    );
    plan.pilot = Some(Pilot {
        map: g.name.clone(),
        rule: rule_name,
        batches_per_trial: PILOT_BATCHES,
        first_batch: first,
        trials: vec![
            PilotTrial {
                queries: q_a,
                variance: va,
                work_s: ta,
            },
            PilotTrial {
                queries: q_b,
                variance: vb,
                work_s: tb,
            },
        ],
        query_variance: f.a,
        photon_variance: f.b,
        fixed_s: f.t0,
        per_query_s: f.t1,
        default_queries: q_a,
        queries: f.queries,
        predicted_gain: f.gain,
        wall_s: start.elapsed().as_secs_f64(),
        why,
    });
    plan.run.maps[m].queries = f.queries;
    plan.luminance_maps = map_lines(trials.scene, &plan.run.maps);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Trials drawn from an exact model give back its optimum.
    #[test]
    fn the_fit_recovers_the_optimum_of_an_exact_model() {
        let (a, b, t0, t1) = (2.0, 0.01, 1.0, 0.02);
        let v = |q: f64| a / q + b;
        let t = |q: f64| t0 + t1 * q;
        let f = fit(4, v(4.0), t(4.0), 16, v(16.0), t(16.0), 256);
        assert!((f.a - a).abs() < 1e-9 && (f.b - b).abs() < 1e-12);
        assert!((f.t0 - t0).abs() < 1e-9 && (f.t1 - t1).abs() < 1e-12);
        let best = (a * t0 / (b * t1)).sqrt(); // 100
        assert_eq!(f.queries, best.round() as u32);
        // The optimum beats its neighbours, and the gain is the model's.
        let eff = |q: f64| 1.0 / (v(q) * t(q));
        assert!(eff(best) > eff(0.8 * best) && eff(best) > eff(1.25 * best));
        assert!((f.gain - eff(100.0) / eff(4.0)).abs() < 1e-9);
    }

    #[test]
    fn the_fit_keeps_the_default_without_evidence_and_caps_the_rest() {
        // Variance no lower with more queries: keep the first trial's Q.
        let f = fit(4, 1.0, 1.0, 16, 1.05, 1.2, 256);
        assert_eq!((f.queries, f.gain), (4, 1.0));
        // Variance ∝ 1/Q exactly (b = 0): the cap.
        let f = fit(4, 1.0, 1.0, 16, 0.25, 1.2, 256);
        assert_eq!(f.queries, 256);
        // An optimum past the cap is clamped to it.
        let f = fit(4, 1.0, 1.0, 16, 0.2501, 1.0001, 64);
        assert_eq!(f.queries, 64);
    }

    #[test]
    fn relative_variance_follows_the_rule() {
        // Two cells, four batches: cell 0 spread ±1 about 10, cell 1 ±2 about 1.
        let batches: Vec<Vec<f64>> = [1.0, -1.0, 1.0, -1.0]
            .iter()
            .map(|s| vec![10.0 + s, 1.0 + 2.0 * s])
            .collect();
        let mean = [10.0, 1.0];
        let (v0, v1) = (4.0 / 3.0, 16.0 / 3.0); // unbiased variances
        let map = relative_variance(&batches, &mean, MapError::Map, [2, 1]);
        assert!((map - (v0 + v1) / 2.0 / (5.5 * 5.5)).abs() < 1e-12);
        let cells = relative_variance(&batches, &mean, MapError::Cells, [2, 1]);
        assert!((cells - (v0 / 100.0 + v1 / 1.0) / 2.0).abs() < 1e-12);
    }
}

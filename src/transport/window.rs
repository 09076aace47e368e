//! A weight window over a luminance map's body: forward photons are split
//! where the map is dim and rouletted where it is bright, so every cell is
//! fed about the same number of collisions and the dim cells converge at the
//! bright ones' rate (the weight windows of deep-penetration transport:
//! Booth, "A weight window/importance generator for Monte Carlo streaming
//! problems", LA-UR-83-2135 (1983); the adjoint-set windows of CADIS, Wagner
//! & Haghighat, Nucl. Sci. Eng. 128 (1998) 186).
//!
//! The window's centre under cell c is w_c = r_c · w₀ (w₀ the ray's start
//! weight, r_c ≤ 1 the cell's luminance over the brightest's, from a pilot).
//! After each collision inside the body, a photon of weight w under cell c
//! - above 2 w_c is split into n = ⌈w / w_c⌉ (≤ MAX_SPLIT) copies of w/n;
//! - below w_c / 2 survives with probability w / w_c at weight w_c, its
//!   gain or loss tallied as roulette (the balance closes exactly).
//!
//! Both keep every tally's expectation: a split's copies carry the weight
//! between them, and roulette's expected weight is w. So a run with a window
//! estimates what a run without one does (tests/pilot.rs compares them cell
//! by cell); only the variance moves, toward the dim cells.

use glam::DVec3;

/// Most copies one split makes.
pub const MAX_SPLIT: u32 = 64;

/// Smallest relative centre of a window set from a plain (unwindowed) look
/// at the map: its cells dimmer than this are known too poorly (a few
/// photons each) to set a centre by, and a centre set low by their noise
/// would split there without bound.
pub const FIRST_LOOK_FLOOR: f64 = 1e-3;

/// Smallest relative centre of a window set from a windowed look, whose dim
/// cells are as well known as its bright ones: it only bounds the work where
/// a cell saw nothing.
pub const MIN_CENTRE: f64 = 1e-6;

#[derive(Clone, Debug, PartialEq)]
pub struct WeightWindow {
    /// The region (the map's body) photons are windowed in.
    pub region: u32,
    /// The map's face rectangle: its origin, and its full-extent axes over
    /// their squared lengths (p − origin)·du is the fraction along u.
    pub origin: DVec3,
    pub du: DVec3,
    pub dv: DVec3,
    pub cells: [usize; 2],
    /// Per cell (first index fastest): r_c in [floor, 1].
    pub centre: Vec<f64>,
}

/// What the window does to a photon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WindowAction {
    Keep,
    /// Go on as `n` photons of weight `w` each.
    Split {
        n: u32,
        w: f64,
    },
    /// Go on at weight `w` (the window's centre).
    Survive {
        w: f64,
    },
    Kill,
}

impl WeightWindow {
    /// From a map's cell luminances: r_c = L_c / max L, floored at `floor`.
    pub fn from_map(
        region: u32,
        origin: DVec3,
        u: DVec3,
        v: DVec3,
        cells: [usize; 2],
        l: &[f64],
        floor: f64,
    ) -> Option<WeightWindow> {
        let max = l.iter().copied().fold(0.0, f64::max);
        if !(max > 0.0) {
            return None;
        }
        Some(WeightWindow {
            region,
            origin,
            du: u / u.length_squared(),
            dv: v / v.length_squared(),
            cells,
            centre: l.iter().map(|x| (x / max).clamp(floor, 1.0)).collect(),
        })
    }

    /// The relative centre under point p (its projection on the face).
    #[inline]
    pub fn centre_at(&self, p: DVec3) -> f64 {
        let rel = p - self.origin;
        let (fu, fv) = (rel.dot(self.du), rel.dot(self.dv));
        let i = ((fu * self.cells[0] as f64).max(0.0) as usize).min(self.cells[0] - 1);
        let j = ((fv * self.cells[1] as f64).max(0.0) as usize).min(self.cells[1] - 1);
        self.centre[j * self.cells[0] + i]
    }

    /// The window's verdict on a photon of weight `w` (start weight `w0`)
    /// at p; `xi` uniform in [0, 1) decides roulette.
    #[inline]
    pub fn check(&self, p: DVec3, w: f64, w0: f64, xi: f64) -> WindowAction {
        let wc = self.centre_at(p) * w0;
        if w > 2.0 * wc {
            let n = ((w / wc).ceil() as u32).min(MAX_SPLIT);
            WindowAction::Split {
                n,
                w: w / f64::from(n),
            }
        } else if w < 0.5 * wc {
            if xi * wc < w {
                WindowAction::Survive { w: wc }
            } else {
                WindowAction::Kill
            }
        } else {
            WindowAction::Keep
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window() -> WeightWindow {
        WeightWindow::from_map(
            1,
            DVec3::ZERO,
            DVec3::X * 10.0,
            DVec3::Y * 4.0,
            [2, 1],
            &[8.0, 0.08],
            FIRST_LOOK_FLOOR,
        )
        .expect("lit")
    }

    #[test]
    fn centres_follow_the_map_and_its_cells() {
        let w = window();
        assert_eq!(w.centre, vec![1.0, 0.01]);
        assert_eq!(w.centre_at(DVec3::new(2.0, 1.0, -3.0)), 1.0);
        assert_eq!(w.centre_at(DVec3::new(7.0, 1.0, 0.0)), 0.01);
        // Outside the rectangle: the nearest cell.
        assert_eq!(w.centre_at(DVec3::new(12.0, 9.0, 0.0)), 0.01);
        assert!(
            WeightWindow::from_map(
                1,
                DVec3::ZERO,
                DVec3::X,
                DVec3::Y,
                [1, 1],
                &[0.0],
                MIN_CENTRE
            )
            .is_none()
        );
    }

    /// Splitting keeps the weight exactly; roulette keeps it in expectation.
    #[test]
    fn the_window_keeps_the_expected_weight() {
        let w = window();
        let dim = DVec3::new(7.0, 1.0, 0.0); // centre 0.01 w0
        match w.check(dim, 1.0, 1.0, 0.5) {
            WindowAction::Split { n, w: each } => {
                assert_eq!(n, MAX_SPLIT);
                assert!((f64::from(n) * each - 1.0).abs() < 1e-15);
            }
            a => panic!("{a:?}"),
        }
        match w.check(dim, 0.05, 1.0, 0.0) {
            WindowAction::Split { n, w: each } => assert!(n == 5 && (each - 0.01).abs() < 1e-15),
            a => panic!("{a:?}"),
        }
        assert_eq!(w.check(dim, 0.015, 1.0, 0.3), WindowAction::Keep);
        // Roulette below half the centre: E[weight] = w.
        let bright = DVec3::new(2.0, 1.0, 0.0);
        let n = 100_000;
        let mut sum = 0.0;
        for k in 0..n {
            let xi = (k as f64 + 0.5) / n as f64;
            if let WindowAction::Survive { w: after } = w.check(bright, 0.2, 1.0, xi) {
                sum += after;
            }
        }
        assert!((sum / n as f64 - 0.2).abs() < 1e-4, "{}", sum / n as f64);
    }
}

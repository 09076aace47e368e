//! Far-field (goniometric) binning about an axis. θ is the polar angle from
//! `axis`, φ the azimuth from `phi_zero` toward axis × phi_zero. Bins are
//! centred on the grid a goniophotometer reports: θ_j = jΔθ (j = 0..180/Δθ;
//! the first and last are half-width caps), φ_k = kΔφ (k = 0..360/Δφ − 1,
//! each spanning φ_k ± Δφ/2). Intensity = flux in the bin / its solid angle.
//! The two pole caps are one direction each: a photon there is shared by all
//! the cap's φ bins, so they hold the cap's mean and every C-plane agrees.
//! Stokes vectors are summed in one frame per bin: e∥ = e_θ of the bin's
//! centre (phi_zero at the caps), carried to each photon's direction; a frame
//! that turned with each photon's own φ would cancel the polarization of a
//! bin near the pole.

use glam::DVec3;

use crate::device::FarFieldDef;
use crate::polarization::Stokes;
use crate::tally::layout::Layout;
use crate::tally::ray::RayTally;

#[derive(Clone, Debug)]
pub struct FarFieldBins {
    pub axis: DVec3,
    pub x: DVec3,
    pub y: DVec3,
    pub theta_step: f64,
    pub phi_step: f64,
    theta_step_deg: f64,
    phi_step_deg: f64,
    pub n_theta: usize,
    pub n_phi: usize,
    /// Transmission axes of the observer's ideal linear analysers.
    pub analysers: Vec<DVec3>,
    /// e∥ of each bin's Stokes frame: e_θ at its centre (phi_zero at the caps).
    frames: Vec<DVec3>,
    /// Only light leaving through this face (scene face id).
    pub face: Option<u32>,
    /// Within it, only light leaving through this disc (centre, radius mm).
    pub spot: Option<(DVec3, f64)>,
}

impl FarFieldBins {
    /// `face`: the scene's id of `def.face` (None: light from everywhere).
    pub fn new(def: &FarFieldDef, face: Option<u32>) -> FarFieldBins {
        let n_theta = (180.0 / def.theta_step_deg).round() as usize + 1;
        let n_phi = (360.0 / def.phi_step_deg).round() as usize;
        let y = def.axis.cross(def.phi_zero);
        let frames = (0..n_theta * n_phi)
            .map(|b| {
                let (j, k) = (b / n_phi, b % n_phi);
                if j == 0 || j == n_theta - 1 {
                    return def.phi_zero;
                }
                let theta = (j as f64 * def.theta_step_deg).to_radians();
                let phi = (k as f64 * def.phi_step_deg).to_radians();
                // e_θ = ∂d/∂θ at the centre d = sin θ (cos φ x + sin φ y) + cos θ axis.
                theta.cos() * (phi.cos() * def.phi_zero + phi.sin() * y) - theta.sin() * def.axis
            })
            .collect();
        FarFieldBins {
            axis: def.axis,
            x: def.phi_zero,
            y: def.axis.cross(def.phi_zero),
            theta_step: def.theta_step_deg.to_radians(),
            theta_step_deg: def.theta_step_deg,
            phi_step_deg: def.phi_step_deg,
            phi_step: def.phi_step_deg.to_radians(),
            n_theta,
            n_phi,
            analysers: def.analysers.iter().map(|a| a.1).collect(),
            frames,
            face,
            spot: def.spot,
        }
    }

    /// Whether light leaving through `face` at `pos` is this far field's.
    #[inline]
    pub fn sees(&self, face: Option<u32>, pos: DVec3) -> bool {
        (self.face.is_none() || self.face == face)
            && self
                .spot
                .is_none_or(|(c, r)| (pos - c).length_squared() <= r * r)
    }

    pub fn len(&self) -> usize {
        self.n_theta * self.n_phi
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    #[inline]
    pub fn bin(&self, d: DVec3) -> usize {
        let c = d.dot(self.axis).clamp(-1.0, 1.0);
        let theta = c.acos();
        let j = ((theta / self.theta_step + 0.5).floor() as usize).min(self.n_theta - 1);
        let phi = d
            .dot(self.y)
            .atan2(d.dot(self.x))
            .rem_euclid(2.0 * std::f64::consts::PI);
        let k = ((phi / self.phi_step + 0.5).floor() as usize) % self.n_phi;
        j * self.n_phi + k
    }

    /// The bins a photon in `bin` is scored into: the bin itself, or every φ
    /// bin of its ring when it is a pole cap (θ = 0 or 180°).
    #[inline]
    pub fn bins_of_direction(&self, bin: usize) -> std::ops::Range<usize> {
        let j = bin / self.n_phi;
        if j == 0 || j == self.n_theta - 1 {
            j * self.n_phi..(j + 1) * self.n_phi
        } else {
            bin..bin + 1
        }
    }

    /// Score a ray escaping along `dir` with flux `w` into observer `o`'s
    /// bins: intensity in every unit, and — with a Stokes state — Q, U, V in
    /// the bin's (e_θ, e⊥) frame and what each analyser passes; scalar
    /// tracing takes the light as unpolarized (each analyser passes half).
    #[inline(always)]
    pub fn score(
        &self,
        o: usize,
        l: &Layout,
        t: &mut RayTally,
        dir: DVec3,
        w: f64,
        stokes: Option<&Stokes>,
    ) {
        let b = self.bin(dir);
        // A pole cap is one direction: its flux is shared equally by the
        // ring's φ bins, so every C-plane reads the cap's one intensity (IES γ = 0).
        let ring = self.bins_of_direction(b);
        let w = w / ring.len() as f64;
        let stokes = stokes.map(|st| {
            let mut st = *st;
            st.rotate_to(self.frame_at(b, dir), dir);
            st
        });
        for b in ring {
            t.add(l.far_field(o, super::Unit::W, b), l.far_field_stride(o), w);
            match &stokes {
                Some(st) => {
                    for k in 0..3 {
                        t.v[l.far_field_stokes(o, k, b)] += w * st.s[k + 1];
                    }
                    for a in 0..self.analysers.len() {
                        let pass = match self.analyser_passed_axis(a, dir) {
                            Some(p) => st.analyser_pass(p, dir),
                            None => 1.0,
                        };
                        t.v[l.far_field_analyser(o, a, b)] += w * pass;
                    }
                }
                None => {
                    for a in 0..self.analysers.len() {
                        t.v[l.far_field_analyser(o, a, b)] += 0.5 * w;
                    }
                }
            }
        }
    }

    /// The E direction an analyser passes for light travelling along d. The
    /// analyser is an ideal O-type sheet polarizer lying ⊥ the observer axis:
    /// it absorbs E along its absorption axis a = axis × t (t its transmission
    /// axis), so it passes E along d × a. Off-axis, crossed sheets leak, as
    /// real ones do. None when d ∥ a (the sheet absorbs nothing of that ray).
    #[inline]
    pub fn analyser_passed_axis(&self, a: usize, d: DVec3) -> Option<DVec3> {
        let p = d.cross(self.axis.cross(self.analysers[a]));
        let l2 = p.length_squared();
        (l2 > 1e-24).then(|| p / l2.sqrt())
    }

    /// The Stokes e∥ of `bin` for a photon along d: the bin's frame vector
    /// (e_θ at its centre, phi_zero at a cap) made ⊥ d (e⊥ = e∥ × d).
    #[inline]
    pub fn frame_at(&self, bin: usize, d: DVec3) -> DVec3 {
        let e = self.frames[bin];
        let v = e - e.dot(d) * d;
        let l2 = v.length_squared();
        if l2 > 1e-24 {
            v / l2.sqrt()
        } else {
            crate::polarization::stokes::perpendicular(d, self.x)
        }
    }

    /// (θ centre, φ centre) in degrees.
    pub fn centre_deg(&self, bin: usize) -> (f64, f64) {
        let (j, k) = (bin / self.n_phi, bin % self.n_phi);
        (j as f64 * self.theta_step_deg, k as f64 * self.phi_step_deg)
    }

    /// Solid angle of a bin (sr): (cos θlo − cos θhi)·Δφ.
    pub fn solid_angle(&self, bin: usize) -> f64 {
        let j = bin / self.n_phi;
        let lo = ((j as f64 - 0.5) * self.theta_step).max(0.0);
        let hi = ((j as f64 + 0.5) * self.theta_step).min(std::f64::consts::PI);
        (lo.cos() - hi.cos()) * self.phi_step
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_cover_the_sphere() {
        let def = FarFieldDef {
            name: "f".into(),
            axis: DVec3::Z,
            phi_zero: DVec3::X,
            theta_step_deg: 5.0,
            phi_step_deg: 15.0,
            analysers: vec![],
            face: None,
            spot: None,
            conoscope: false,
        };
        let b = FarFieldBins::new(&def, None);
        let total: f64 = (0..b.len()).map(|i| b.solid_angle(i)).sum();
        assert!((total - 4.0 * std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(b.centre_deg(b.bin(DVec3::Z)), (0.0, 0.0));
        assert_eq!(b.centre_deg(b.bin(-DVec3::Z)).0, 180.0);
        let d = DVec3::new(0.0, 1.0, 1.0).normalize();
        assert_eq!(b.centre_deg(b.bin(d)), (45.0, 90.0));
        let d = DVec3::new(1.0, -0.01, 0.0).normalize();
        assert_eq!(b.centre_deg(b.bin(d)), (90.0, 0.0));
    }
}

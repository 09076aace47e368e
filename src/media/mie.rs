//! Lorenz–Mie scattering by a homogeneous sphere, after Bohren & Huffman
//! (1983, "BH"), appendix A (BHMIE), with Wiscombe's (1980) improvements:
//! the series stops at n_stop = x + 4x^{1/3} + 2; the logarithmic derivative
//! D_n(mx) = ψ'_n(mx)/ψ_n(mx) comes from downward recurrence started well
//! above max(n_stop, |mx|) (BH eq. 4.89), so it is stable for any m and x;
//! ψ_n(x), χ_n(x) by upward recurrence (stable for real x).
//!
//! Conventions (BH): time dependence e^{−iωt}; m = n + ik with k ≥ 0 for an
//! absorbing sphere (relative to the host); x = 2π r n_host / λ_vacuum.
//! S1, S2 as BH eq. 4.74; Mueller elements BH eq. 3.16:
//! S11 = (|S2|²+|S1|²)/2, S12 = (|S2|²−|S1|²)/2, S33 = Re(S2 S1*), S34 = Im(S2 S1*).

use num_complex::Complex64 as C;

#[derive(Clone, Debug)]
pub struct Mie {
    pub x: f64,
    pub m: C,
    an: Vec<C>,
    bn: Vec<C>,
    pub qext: f64,
    pub qsca: f64,
    pub qback: f64,
    pub g: f64,
}

/// S1, S2 at one angle.
#[derive(Clone, Copy, Debug)]
pub struct Amplitudes {
    pub s1: C,
    pub s2: C,
}

impl Amplitudes {
    /// (S11, S12, S33, S34), BH eq. 3.16.
    pub fn mueller(&self) -> [f64; 4] {
        let (a1, a2) = (self.s1.norm_sqr(), self.s2.norm_sqr());
        let c = self.s2 * self.s1.conj();
        [0.5 * (a2 + a1), 0.5 * (a2 - a1), c.re, c.im]
    }
}

impl Mie {
    /// Coefficients and efficiencies for relative index m (Im m ≥ 0) and size x > 0.
    pub fn new(m: C, x: f64) -> Mie {
        let n_stop = (x + 4.0 * x.cbrt() + 2.0).ceil() as usize;
        let mx = m * x;
        let n_mx = (n_stop as f64).max(mx.norm()).ceil() as usize + 16;
        // D_n(mx) downward: D_{n−1} = n/(mx) − 1/(D_n + n/(mx)).
        let mut d = vec![C::new(0.0, 0.0); n_mx + 1];
        for n in (1..=n_mx).rev() {
            let k = C::new(n as f64, 0.0) / mx;
            d[n - 1] = k - 1.0 / (d[n] + k);
        }
        let mut an = Vec::with_capacity(n_stop);
        let mut bn = Vec::with_capacity(n_stop);
        // ψ_{−1} = cos x, ψ_0 = sin x; χ_{−1} = −sin x, χ_0 = cos x; ξ = ψ − iχ.
        let (mut psi0, mut psi1) = (x.cos(), x.sin());
        let (mut chi0, mut chi1) = (-x.sin(), x.cos());
        let mut xi1 = C::new(psi1, -chi1);
        for n in 1..=n_stop {
            let nf = n as f64;
            let psi = (2.0 * nf - 1.0) * psi1 / x - psi0;
            let chi = (2.0 * nf - 1.0) * chi1 / x - chi0;
            let xi = C::new(psi, -chi);
            let da = d[n] / m + nf / x;
            let db = d[n] * m + nf / x;
            an.push((da * psi - psi1) / (da * xi - xi1)); // BH eq. 4.88
            bn.push((db * psi - psi1) / (db * xi - xi1));
            psi0 = psi1;
            psi1 = psi;
            chi0 = chi1;
            chi1 = chi;
            xi1 = C::new(psi1, -chi1);
        }
        let mut qext = 0.0;
        let mut qsca = 0.0;
        let mut gq = 0.0;
        let mut back = C::new(0.0, 0.0);
        for i in 0..n_stop {
            let n = (i + 1) as f64;
            let (a, b) = (an[i], bn[i]);
            qext += (2.0 * n + 1.0) * (a + b).re; // BH eq. 4.62
            qsca += (2.0 * n + 1.0) * (a.norm_sqr() + b.norm_sqr()); // BH eq. 4.61
            // Asymmetry (BH eq. 4.92 × Qsca x²/4).
            if i + 1 < n_stop {
                let (a1, b1) = (an[i + 1], bn[i + 1]);
                gq += n * (n + 2.0) / (n + 1.0) * (a * a1.conj() + b * b1.conj()).re;
            }
            gq += (2.0 * n + 1.0) / (n * (n + 1.0)) * (a * b.conj()).re;
            let sign = if (i + 1) % 2 == 0 { 1.0 } else { -1.0 };
            back += (2.0 * n + 1.0) * sign * (a - b);
        }
        let x2 = x * x;
        let qsca = 2.0 / x2 * qsca;
        Mie {
            x,
            m,
            an,
            bn,
            qext: 2.0 / x2 * qext,
            qsca,
            qback: back.norm_sqr() / x2,
            g: 4.0 / (x2 * qsca) * gq,
        }
    }

    pub fn terms(&self) -> usize {
        self.an.len()
    }

    /// S1(θ), S2(θ) at μ = cosθ (BH eq. 4.74), with π_n, τ_n by BH eq. 4.47.
    pub fn amplitudes(&self, mu: f64) -> Amplitudes {
        let mut s1 = C::new(0.0, 0.0);
        let mut s2 = C::new(0.0, 0.0);
        let (mut pi0, mut pi1) = (0.0f64, 1.0f64);
        for i in 0..self.an.len() {
            let n = (i + 1) as f64;
            let tau = n * mu * pi1 - (n + 1.0) * pi0;
            let f = (2.0 * n + 1.0) / (n * (n + 1.0));
            s1 += f * (self.an[i] * pi1 + self.bn[i] * tau);
            s2 += f * (self.an[i] * tau + self.bn[i] * pi1);
            let pi2 = ((2.0 * n + 1.0) * mu * pi1 - (n + 1.0) * pi0) / n;
            pi0 = pi1;
            pi1 = pi2;
        }
        Amplitudes { s1, s2 }
    }

    /// Phase function p(θ) = (|S1|²+|S2|²)/(2π x² Qsca), ∫p dΩ = 1.
    pub fn phase(&self, mu: f64) -> f64 {
        let a = self.amplitudes(mu);
        (a.s1.norm_sqr() + a.s2.norm_sqr())
            / (2.0 * std::f64::consts::PI * self.x * self.x * self.qsca)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rayleigh_limit() {
        // x → 0: Qsca → (8/3) x⁴ |(m²−1)/(m²+2)|², g → 0, DoLP(90°) → 1.
        let m = C::new(1.33, 0.0);
        let x = 0.001;
        let mie = Mie::new(m, x);
        let k = ((m * m - 1.0) / (m * m + 2.0)).norm_sqr();
        assert!((mie.qsca / (8.0 / 3.0 * x.powi(4) * k) - 1.0).abs() < 1e-5);
        assert!(mie.g.abs() < 1e-5);
        let [s11, s12, _, _] = mie.amplitudes(0.0).mueller();
        assert!((-s12 / s11 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn large_and_absorbing_spheres_stay_finite() {
        for (m, x) in [
            (C::new(1.5, 0.0), 2000.0),
            (C::new(1.5, 1.0), 2000.0),
            (C::new(1.07, 0.0), 5000.0),
            (C::new(1.33, 0.0), 0.01),
            (C::new(3.0, 4.0), 50.0),
        ] {
            let mie = Mie::new(m, x);
            for q in [mie.qext, mie.qsca, mie.qback, mie.g] {
                assert!(q.is_finite(), "m={m} x={x}: {mie:?}");
            }
            // Large spheres: extinction paradox, Qext → 2.
            if x >= 2000.0 {
                assert!((mie.qext - 2.0).abs() < 0.02, "Qext {}", mie.qext);
            }
            assert!(mie.qsca <= mie.qext + 1e-9);
            let a = mie.amplitudes(-0.3);
            assert!(a.s1.re.is_finite() && a.s2.im.is_finite());
        }
    }
}

//! Source spectra and exact wavelength sampling. Every analytic spectrum is
//! tabulated at 1 nm over 380–780 nm; a CSV spectrum keeps its own points.
//! Convention: each sample stands for the band around it, as in the CIE 015
//! summation (Σ S(λᵢ) Δλ): the density is linear between samples and each end
//! sample is held for half a step beyond the ends, so ∫S dλ equals the CIE sum
//! exactly for evenly spaced data. Sampling inverts the CDF of that
//! piecewise-linear density exactly (no RGB, no snapping).

use super::cie::{KM_LM_PER_W, photopic_v, xyz_bar};
use super::range::{LAMBDA_MAX_NM, LAMBDA_MIN_NM};

/// Named phosphor-converted white LEDs: a blue pump (450 nm, FWHM 20 nm) plus
/// one broad phosphor band (FWHM 120 nm). Peak and height were fitted so that
/// the CCT lands near the named value with |Duv| < 0.001 (CIE 1960 uv, 1 nm
/// sums over 380–780 nm): warm ≈ 3030 K, neutral ≈ 3950 K, cool ≈ 6580 K.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WhiteLed {
    Warm,
    Neutral,
    Cool,
}

impl WhiteLed {
    /// (phosphor peak nm, phosphor peak height relative to the blue peak).
    fn phosphor(self) -> (f64, f64) {
        match self {
            WhiteLed::Warm => (592.0, 1.5),
            WhiteLed::Neutral => (580.0, 0.85),
            WhiteLed::Cool => (564.0, 0.45),
        }
    }
}

/// Unit-peak Gaussian with the given FWHM: exp(−4 ln2 (λ−λ0)²/FWHM²).
pub fn gaussian(lambda: f64, peak: f64, fwhm: f64) -> f64 {
    (-4.0 * std::f64::consts::LN_2 * (lambda - peak).powi(2) / (fwhm * fwhm)).exp()
}

/// Planck spectral radiance per nm, W·sr⁻¹·m⁻²·nm⁻¹, with c1 = 2hc² (as
/// c1L = 3.741771e-16/π W·m²·sr⁻¹) and c2 = 1.4388e-2 m·K (CIE 15).
pub fn planck(lambda_nm: f64, temperature_k: f64) -> f64 {
    const C1: f64 = 3.741771e-16;
    const C2: f64 = 1.4388e-2;
    let l = lambda_nm * 1e-9;
    C1 / std::f64::consts::PI / (l.powi(5) * ((C2 / (l * temperature_k)).exp() - 1.0)) * 1e-9
}

/// A piecewise-linear spectral density with its sampling CDF.
#[derive(Clone, Debug)]
pub struct Tabulated {
    lambda: Vec<f64>,
    value: Vec<f64>,
    /// cdf[i] = ∫ from lambda[0] to lambda[i], normalized so cdf.last() = 1.
    cdf: Vec<f64>,
    /// Total ∫ S dλ in the spectrum's own units × nm.
    integral: f64,
}

#[derive(Clone, Debug)]
pub enum Spectrum {
    /// A single wavelength (nm): no spectral sampling needed.
    Monochromatic(f64),
    Tabulated(Tabulated),
}

/// Why a set of points is not a usable spectrum (the device layer adds paths).
#[derive(Debug, Clone, PartialEq)]
pub enum SpectrumError {
    TooFewPoints,
    NotIncreasing(usize),
    Negative(usize),
    NotFinite(usize),
    AllZero,
}

impl std::fmt::Display for SpectrumError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SpectrumError::TooFewPoints => write!(f, "a spectrum needs at least 2 points"),
            SpectrumError::NotIncreasing(i) => write!(
                f,
                "wavelengths must be strictly increasing (point {} repeats or goes back)",
                i + 1
            ),
            SpectrumError::Negative(i) => write!(f, "value at point {} is negative", i + 1),
            SpectrumError::NotFinite(i) => write!(f, "point {} is not a finite number", i + 1),
            SpectrumError::AllZero => write!(f, "the spectrum is zero everywhere"),
        }
    }
}

impl Tabulated {
    pub fn new(lambda: Vec<f64>, value: Vec<f64>) -> Result<Self, SpectrumError> {
        if lambda.len() < 2 || lambda.len() != value.len() {
            return Err(SpectrumError::TooFewPoints);
        }
        for i in 0..lambda.len() {
            if !lambda[i].is_finite() || !value[i].is_finite() {
                return Err(SpectrumError::NotFinite(i));
            }
            if value[i] < 0.0 {
                return Err(SpectrumError::Negative(i));
            }
            if i > 0 && lambda[i] <= lambda[i - 1] {
                return Err(SpectrumError::NotIncreasing(i));
            }
        }
        // Hold each end sample for half a step (the CIE summation's end bands).
        let (mut lambda, mut value) = (lambda, value);
        let n = lambda.len();
        let (h0, h1) = (
            0.5 * (lambda[1] - lambda[0]),
            0.5 * (lambda[n - 1] - lambda[n - 2]),
        );
        let (v0, v1) = (value[0], value[n - 1]);
        lambda.insert(0, lambda[0] - h0);
        value.insert(0, v0);
        lambda.push(lambda[n] + h1);
        value.push(v1);
        let mut cdf = Vec::with_capacity(lambda.len());
        cdf.push(0.0);
        for i in 1..lambda.len() {
            let seg = 0.5 * (value[i] + value[i - 1]) * (lambda[i] - lambda[i - 1]);
            cdf.push(cdf[i - 1] + seg);
        }
        let integral = *cdf.last().unwrap_or(&0.0);
        if !(integral > 0.0) {
            return Err(SpectrumError::AllZero);
        }
        for c in cdf.iter_mut() {
            *c /= integral;
        }
        Ok(Tabulated {
            lambda,
            value,
            cdf,
            integral,
        })
    }

    /// Tabulate f at 1 nm over 380–780 nm.
    pub fn from_fn(f: impl Fn(f64) -> f64) -> Result<Self, SpectrumError> {
        let n = (LAMBDA_MAX_NM - LAMBDA_MIN_NM) as usize + 1;
        let lambda: Vec<f64> = (0..n).map(|i| LAMBDA_MIN_NM + i as f64).collect();
        let value = lambda.iter().map(|&l| f(l)).collect();
        Tabulated::new(lambda, value)
    }

    pub fn eval(&self, l: f64) -> f64 {
        if l < self.lambda[0] || l > *self.lambda.last().unwrap_or(&0.0) {
            return 0.0;
        }
        let i = self
            .lambda
            .partition_point(|&x| x <= l)
            .clamp(1, self.lambda.len() - 1);
        let (l0, l1) = (self.lambda[i - 1], self.lambda[i]);
        let f = (l - l0) / (l1 - l0);
        self.value[i - 1] + (self.value[i] - self.value[i - 1]) * f
    }

    /// Inverse-CDF sample of the piecewise-linear density: pick the segment
    /// from the CDF, then solve the quadratic of the linear density in it.
    pub fn sample(&self, u: f64) -> f64 {
        let n = self.cdf.len();
        let i = self.cdf.partition_point(|&c| c <= u).clamp(1, n - 1);
        let (c0, c1) = (self.cdf[i - 1], self.cdf[i]);
        let (l0, l1) = (self.lambda[i - 1], self.lambda[i]);
        let (v0, v1) = (self.value[i - 1], self.value[i]);
        let h = l1 - l0;
        if c1 <= c0 {
            return l0;
        }
        // Fraction of the segment's mass wanted, then solve
        // v0·x + (v1−v0)·x²/(2h) = r·(v0+v1)·h/2 for x ∈ [0, h].
        let r = ((u - c0) / (c1 - c0)).clamp(0.0, 1.0);
        let a = (v1 - v0) / (2.0 * h);
        let target = r * 0.5 * (v0 + v1) * h;
        let x = if a.abs() * h < 1e-12 * (v0 + v1).max(1e-300) {
            target / v0.max(1e-300)
        } else {
            // Numerically stable root: x = 2·target / (v0 + sqrt(v0² + 4·a·target)).
            let disc = (v0 * v0 + 4.0 * a * target).max(0.0);
            2.0 * target / (v0 + disc.sqrt()).max(1e-300)
        };
        (l0 + x.clamp(0.0, h)).clamp(l0, l1)
    }

    /// ∫ S dλ (spectrum units × nm).
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// ∫ g(λ) S(λ) dλ / ∫ S dλ for the piecewise-linear density, by a fine
    /// (0.05 nm) midpoint rule: the expectation of g at a sampled wavelength.
    pub fn mean_of(&self, g: impl Fn(f64) -> f64) -> f64 {
        let mut acc = 0.0;
        for w in self.lambda.windows(2) {
            let steps = ((w[1] - w[0]) / 0.05).ceil().max(1.0) as usize;
            let h = (w[1] - w[0]) / steps as f64;
            for k in 0..steps {
                let l = w[0] + (k as f64 + 0.5) * h;
                acc += g(l) * self.eval(l) * h;
            }
        }
        acc / self.integral
    }

    pub fn range(&self) -> (f64, f64) {
        (self.lambda[0], *self.lambda.last().unwrap_or(&0.0))
    }
}

impl Spectrum {
    pub fn white_led(kind: WhiteLed) -> Spectrum {
        let (peak, height) = kind.phosphor();
        Spectrum::Tabulated(
            Tabulated::from_fn(|l| gaussian(l, 450.0, 20.0) + height * gaussian(l, peak, 120.0))
                .expect("white LED model is a valid spectrum"),
        )
    }

    pub fn blackbody(temperature_k: f64) -> Result<Spectrum, SpectrumError> {
        Ok(Spectrum::Tabulated(Tabulated::from_fn(|l| {
            planck(l, temperature_k)
        })?))
    }

    pub fn gaussian(peak_nm: f64, fwhm_nm: f64) -> Result<Spectrum, SpectrumError> {
        Ok(Spectrum::Tabulated(Tabulated::from_fn(|l| {
            gaussian(l, peak_nm, fwhm_nm)
        })?))
    }

    /// Sample a wavelength (nm) from u ∈ [0, 1).
    #[inline]
    pub fn sample(&self, u: f64) -> f64 {
        match self {
            Spectrum::Monochromatic(l) => *l,
            Spectrum::Tabulated(t) => t.sample(u),
        }
    }

    /// Luminous efficacy of the radiation that is sampled, lm/W:
    /// K = Km ∫ V S dλ / ∫ S dλ (docs/method.md §4). Consistent with the tracer's
    /// per-ray photometric weight Km·V(λ), so emitted lm tallies to the input.
    pub fn luminous_efficacy(&self) -> f64 {
        match self {
            Spectrum::Monochromatic(l) => KM_LM_PER_W * photopic_v(*l),
            Spectrum::Tabulated(t) => KM_LM_PER_W * t.mean_of(photopic_v),
        }
    }

    /// CIE 1931 XYZ of one watt of this radiation, in lm-scaled units
    /// (Y = luminous efficacy, X and Z likewise scaled by Km).
    pub fn xyz_per_w(&self) -> [f64; 3] {
        match self {
            Spectrum::Monochromatic(l) => {
                let c = xyz_bar(*l);
                [KM_LM_PER_W * c[0], KM_LM_PER_W * c[1], KM_LM_PER_W * c[2]]
            }
            Spectrum::Tabulated(t) => {
                let mut out = [0.0; 3];
                for (k, o) in out.iter_mut().enumerate() {
                    *o = KM_LM_PER_W * t.mean_of(|l| xyz_bar(l)[k]);
                }
                out
            }
        }
    }

    pub fn is_monochromatic(&self) -> bool {
        matches!(self, Spectrum::Monochromatic(_))
    }

    pub fn range(&self) -> (f64, f64) {
        match self {
            Spectrum::Monochromatic(l) => (*l, *l),
            Spectrum::Tabulated(t) => t.range(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_a_linear_ramp_matches_its_cdf() {
        // Density ∝ λ−400 on [400, 500], then held at 1 up to 550 (the end band):
        // mass 50 + 50; CDF = ((λ−400)/100)²/2 below 500.
        let t = Tabulated::new(vec![400.0, 500.0], vec![0.0, 1.0]).unwrap();
        assert_eq!(t.range(), (350.0, 550.0));
        assert!((t.integral() - 100.0).abs() < 1e-12);
        for u in [0.0, 0.1, 0.25, 0.3, 0.4999] {
            let l = t.sample(u);
            let expect = 400.0 + 100.0 * (2.0 * u).sqrt();
            assert!((l - expect).abs() < 1e-9, "u={u}: {l} vs {expect}");
        }
    }

    #[test]
    fn sampled_histogram_follows_the_density() {
        // Chi-square-like check on a two-peak spectrum: bin frequencies of
        // stratified samples against the piecewise-linear integral per bin.
        let s = Spectrum::white_led(WhiteLed::Neutral);
        let Spectrum::Tabulated(t) = &s else {
            unreachable!()
        };
        let n = 200_000;
        let mut bins = vec![0usize; 40];
        for i in 0..n {
            let l = t.sample((i as f64 + 0.5) / n as f64);
            bins[(((l - 380.0) / 10.0) as usize).min(39)] += 1;
        }
        for (b, &count) in bins.iter().enumerate() {
            let lo = 380.0 + 10.0 * b as f64;
            let p = t.mean_of(|l| if l >= lo && l < lo + 10.0 { 1.0 } else { 0.0 });
            let expect = p * n as f64;
            assert!(
                (count as f64 - expect).abs() <= 4.0 * expect.sqrt() + 2.0,
                "bin {b}: {count} vs {expect}"
            );
        }
    }

    #[test]
    fn rejects_bad_points() {
        assert_eq!(
            Tabulated::new(vec![400.0], vec![1.0]).unwrap_err(),
            SpectrumError::TooFewPoints
        );
        assert_eq!(
            Tabulated::new(vec![400.0, 400.0], vec![1.0, 1.0]).unwrap_err(),
            SpectrumError::NotIncreasing(1)
        );
        assert_eq!(
            Tabulated::new(vec![400.0, 500.0], vec![1.0, -1.0]).unwrap_err(),
            SpectrumError::Negative(1)
        );
        assert_eq!(
            Tabulated::new(vec![400.0, 500.0], vec![0.0, 0.0]).unwrap_err(),
            SpectrumError::AllZero
        );
    }

    #[test]
    fn monochromatic_555_has_peak_efficacy() {
        let k = Spectrum::Monochromatic(555.0).luminous_efficacy();
        assert!((k - 683.0).abs() < 0.1, "{k}");
    }
}

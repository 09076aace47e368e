//! Sources: LEDs and beams, their patterns (tables, measured C-γ files),
//! spectra, fluxes, frames and polarization.

use super::*;
use crate::sources::ray_file::{self, FluxUnit, RayFormat, RaySet};

impl Ctx {
    /// A measured C-γ table as an LED pattern: a table I(γ) when every
    /// C-plane is the same (rotational symmetry), else I(C, γ) resolved.
    pub(super) fn c_gamma_pattern(
        &self,
        path: &str,
        phot: &crate::photometry::Photometry,
    ) -> R<Pattern> {
        let rows = &phot.cd;
        if rows.iter().all(|r| r == &rows[0]) {
            return Ok(Pattern::Table(self.angular_table(
                path,
                &phot.gamma_deg,
                &phot.mean_over_c(),
            )?));
        }
        // Every value finite and ≥ 0; the γ grid checked as a table's (with the
        // C-summed values, so that a dark C-plane is allowed); C increasing.
        for (k, row) in rows.iter().enumerate() {
            if let Some(v) = row.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return self.err(
                    path,
                    format!("C = {}°: intensity {v} must be ≥ 0", phot.c_deg[k]),
                );
            }
        }
        let summed: Vec<f64> = (0..phot.gamma_deg.len())
            .map(|j| rows.iter().map(|r| r.get(j).copied().unwrap_or(0.0)).sum())
            .collect();
        self.check_angular(path, &phot.gamma_deg, &summed)?;
        if rows.iter().any(|r| r.len() != phot.gamma_deg.len()) {
            return self.err(path, "every C-plane needs one value per γ angle");
        }
        if phot.c_deg.windows(2).any(|w| w[1] <= w[0]) {
            return self.err(path, "C angles must be strictly increasing");
        }
        match crate::sources::pattern::CGammaPattern::new(
            &phot.gamma_deg,
            &phot.c_deg,
            rows.clone(),
        ) {
            Some(p) => Ok(Pattern::CGamma(Box::new(p))),
            None => self.err(path, "the table has no positive values"),
        }
    }

    /// The checks of a tabulated angular distribution: angles in [0, 180]
    /// degrees, strictly increasing, values finite and ≥ 0.
    fn check_angular(&self, path: &str, theta_deg: &[f64], value: &[f64]) -> R<()> {
        if theta_deg.len() < 2 || theta_deg.len() != value.len() {
            return self.err(path, "angles and values need the same length, at least 2");
        }
        for (i, (&t, &v)) in theta_deg.iter().zip(value).enumerate() {
            if !(t.is_finite() && (0.0..=180.0).contains(&t)) {
                return self.err(
                    path,
                    format!("angle {} must lie in [0, 180] degrees, got {t}", i + 1),
                );
            }
            if i > 0 && t <= theta_deg[i - 1] {
                return self.err(
                    path,
                    format!("angles must be strictly increasing (entry {})", i + 1),
                );
            }
            if !(v.is_finite() && v >= 0.0) {
                return self.err(path, format!("value {} must be ≥ 0, got {v}", i + 1));
            }
        }
        if !value.iter().any(|&v| v > 0.0) {
            return self.err(path, "the table has no positive values");
        }
        Ok(())
    }

    pub(super) fn angular_table(
        &self,
        path: &str,
        theta_deg: &[f64],
        value: &[f64],
    ) -> R<AngularTable> {
        self.check_angular(path, theta_deg, value)?;
        let th = theta_deg.iter().map(|t| t.to_radians()).collect();
        match AngularTable::new(th, value.to_vec()) {
            Some(t) => Ok(t),
            None => self.err(path, "the table has no positive values"),
        }
    }

    pub(super) fn spectrum(&self, path: &str, s: &RawSpectrum) -> R<Spectrum> {
        let tab = |r: Result<Spectrum, crate::spectral::spectrum::SpectrumError>| -> R<Spectrum> {
            r.or_else(|e| self.err(path, e.to_string()))
        };
        match s {
            RawSpectrum::WhiteLed { variant } => {
                let v = match self.choice(&format!("{path}.variant"), variant)? {
                    RawWhiteLed::Warm => WhiteLed::Warm,
                    RawWhiteLed::Neutral => WhiteLed::Neutral,
                    RawWhiteLed::Cool => WhiteLed::Cool,
                };
                Ok(Spectrum::white_led(v))
            }
            RawSpectrum::Blackbody { temperature_k } => {
                let t = self.positive(&format!("{path}.temperature_k"), *temperature_k)?;
                if !(500.0..=100_000.0).contains(&t) {
                    return self.err(
                        format!("{path}.temperature_k"),
                        format!("must lie in 500..100000 K, got {t}"),
                    );
                }
                tab(Spectrum::blackbody(t))
            }
            RawSpectrum::Gaussian { peak_nm, fwhm_nm } => {
                let p = self.positive(&format!("{path}.peak_nm"), *peak_nm)?;
                let w = self.positive(&format!("{path}.fwhm_nm"), *fwhm_nm)?;
                if w < 2.0 {
                    return self.err(format!("{path}.fwhm_nm"), "narrower than the 1 nm tabulation can represent; use a monochromatic spectrum");
                }
                tab(Spectrum::gaussian(p, w))
            }
            RawSpectrum::Monochromatic { wavelength_nm } => {
                let l = self.positive(&format!("{path}.wavelength_nm"), *wavelength_nm)?;
                if !WAVELENGTH_NM.contains(&l) {
                    return self.err(
                        format!("{path}.wavelength_nm"),
                        format!(
                            "must lie in {}..{} nm, got {l}",
                            WAVELENGTH_NM.start(),
                            WAVELENGTH_NM.end()
                        ),
                    );
                }
                Ok(Spectrum::Monochromatic(l))
            }
            RawSpectrum::Csv { file } => {
                let rows = self.csv2(&format!("{path}.file"), file)?;
                // The materials' dispersion formulas and the CIE tables hold
                // within this range; outside it (a Sellmeier pole below
                // ~150 nm, negative or nonsense wavelengths) nothing is defined.
                if let Some(i) = rows.iter().position(|&(l, _)| !WAVELENGTH_NM.contains(&l)) {
                    return self.err(
                        format!("{path}.file"),
                        format!(
                            "{file} line {}: wavelength {} nm outside {}..{} nm, where the materials are defined",
                            i + 2,
                            rows[i].0,
                            WAVELENGTH_NM.start(),
                            WAVELENGTH_NM.end()
                        ),
                    );
                }
                let (l, v): (Vec<f64>, Vec<f64>) = rows.into_iter().unzip();
                Tabulated::new(l, v)
                    .map(Spectrum::Tabulated)
                    .or_else(|e| self.err(format!("{path}.file"), format!("{file}: {e}")))
            }
        }
    }

    /// Convert a flux spec to watts with the spectrum's luminous efficacy.
    pub(super) fn flux(&self, path: &str, f: &RawFlux, spectrum: &Spectrum) -> R<f64> {
        self.flux_with_efficacy(path, f, spectrum.luminous_efficacy())
    }

    /// Convert a flux spec to watts at efficacy `k` (lm/W).
    fn flux_with_efficacy(&self, path: &str, f: &RawFlux, k: f64) -> R<f64> {
        match (f.lm, f.w) {
            (Some(lm), None) => {
                let lm = self.positive(&format!("{path}.lm"), lm)?;
                if !(k > 0.0) {
                    return self.err(
                        format!("{path}.lm"),
                        "the spectrum has no visible light (efficacy 0 lm/W): give the flux in w",
                    );
                }
                Ok(lm / k)
            }
            (None, Some(w)) => self.positive(&format!("{path}.w"), w),
            _ => return self.err(path, "give exactly one of lm or w"),
        }
        .and_then(|w| {
            // Tallies square the weights for their errors: bounded, they stay finite.
            if w > MAX_SOURCE_W {
                let key = if f.lm.is_some() { "lm" } else { "w" };
                self.err(
                    format!("{path}.{key}"),
                    format!(
                        "{w:e} W is beyond the largest source this tool traces ({MAX_SOURCE_W:e} W)"
                    ),
                )
            } else {
                Ok(w)
            }
        })
    }

    pub(super) fn source(&self, path: &str, s: &RawSource) -> R<Source> {
        match s {
            RawSource::Led {
                name,
                position,
                direction,
                up,
                size,
                pattern,
                spectrum,
                flux,
                array,
                polarization,
            } => {
                let pos = self.vec3(&format!("{path}.position"), *position)?;
                let frame = self.emitter_frame(path, *direction, *up)?;
                for (i, v) in size.iter().enumerate() {
                    self.non_negative(&format!("{path}.size[{i}]"), *v)?;
                }
                let pattern = match pattern {
                    RawPattern::Lambertian => Pattern::Lambertian,
                    RawPattern::CosN { n } => {
                        let n = self.non_negative(&format!("{path}.pattern.n"), *n)?;
                        if n > 10_000.0 {
                            return self.err(format!("{path}.pattern.n"), "must be ≤ 10000");
                        }
                        Pattern::CosN(n)
                    }
                    RawPattern::Ies { file } | RawPattern::Ldt { file } => {
                        let p = format!("{path}.pattern.file");
                        let full = self.resolve_file(file);
                        let text = crate::device::files::read_text_capped(
                            &full,
                            crate::device::files::MAX_TABLE_BYTES,
                        )
                        .or_else(|e| self.err(&p, format!("{}: {e}", full.display())))?;
                        let parsed = match pattern {
                            RawPattern::Ldt { .. } => crate::photometry::parse_ldt(&text),
                            _ => crate::photometry::parse_ies(&text),
                        };
                        let phot = parsed
                            .and_then(|t| t.full_circle())
                            .or_else(|e| self.err(&p, format!("{}: {e}", full.display())))?;
                        self.c_gamma_pattern(&p, &phot)?
                    }
                    RawPattern::Table { file } => {
                        let p = format!("{path}.pattern.file");
                        let rows = self.csv2(&p, file)?;
                        let (th, v): (Vec<f64>, Vec<f64>) = rows.into_iter().unzip();
                        Pattern::Table(self.angular_table(&p, &th, &v)?)
                    }
                };
                let spectrum = self.spectrum(&format!("{path}.spectrum"), spectrum)?;
                let power_w = self.flux(&format!("{path}.flux"), flux, &spectrum)?;
                let centers = self.centers(path, pos, &frame, array.as_ref())?;
                Ok(Source {
                    name: name.clone(),
                    emitter: Emitter::Led {
                        frame,
                        size: *size,
                        pattern,
                    },
                    spectrum,
                    power_w,
                    centers,
                    stokes: self
                        .polarization(&format!("{path}.polarization"), polarization.as_ref())?,
                })
            }
            RawSource::RayFile {
                name,
                file,
                format,
                position,
                direction,
                up,
                spectrum,
                flux,
                array,
                polarization,
            } => {
                let pos = self.vec3(&format!("{path}.position"), *position)?;
                let frame = self.emitter_frame(path, *direction, *up)?;
                let (rays, spectrum) = self.ray_file(path, file, *format, spectrum.as_ref())?;
                let power_w = match flux {
                    Some(f) => {
                        let k = rays
                            .efficacy
                            .unwrap_or_else(|| spectrum.luminous_efficacy());
                        self.flux_with_efficacy(&format!("{path}.flux"), f, k)?
                    }
                    None => self.file_flux(path, &rays, &spectrum)?,
                };
                Ok(Source {
                    name: name.clone(),
                    emitter: Emitter::RayFile {
                        frame,
                        rays: std::sync::Arc::new(rays),
                    },
                    spectrum,
                    power_w,
                    centers: self.centers(path, pos, &frame, array.as_ref())?,
                    stokes: self
                        .polarization(&format!("{path}.polarization"), polarization.as_ref())?,
                })
            }
            RawSource::Beam {
                name,
                position,
                direction,
                radius,
                up,
                spectrum,
                flux,
                polarization,
            } => {
                let pos = self.vec3(&format!("{path}.position"), *position)?;
                let frame = self.emitter_frame(path, *direction, *up)?;
                let radius = self.non_negative(&format!("{path}.radius"), *radius)?;
                let spectrum = self.spectrum(&format!("{path}.spectrum"), spectrum)?;
                let power_w = self.flux(&format!("{path}.flux"), flux, &spectrum)?;
                Ok(Source {
                    name: name.clone(),
                    emitter: Emitter::Beam { frame, radius },
                    spectrum,
                    power_w,
                    centers: vec![pos],
                    stokes: self
                        .polarization(&format!("{path}.polarization"), polarization.as_ref())?,
                })
            }
        }
    }

    /// The centres of an emitter's copies: its position, or a row of `array`.
    fn centers(
        &self,
        path: &str,
        pos: DVec3,
        frame: &Frame,
        array: Option<&RawArray>,
    ) -> R<Vec<DVec3>> {
        let Some(a) = array else {
            return Ok(vec![pos]);
        };
        let ap = format!("{path}.array");
        if a.count == 0 || a.count > 100_000 {
            return self.err(format!("{ap}.count"), "must lie in 1..100000");
        }
        let pitch = self.positive(&format!("{ap}.pitch_mm"), a.pitch_mm)?;
        let axis = match a.axis {
            Some(x) => self.unit(&format!("{ap}.axis"), x)?,
            None => frame.s,
        };
        let mid = 0.5 * (a.count as f64 - 1.0);
        Ok((0..a.count)
            .map(|k| pos + axis * (pitch * (k as f64 - mid)))
            .collect())
    }

    /// A ray file read and checked, and the source's spectrum: the file's, or
    /// the device's where the file has none (exactly one of them).
    fn ray_file(
        &self,
        path: &str,
        file: &str,
        format: Option<RawRayFormat>,
        spectrum: Option<&RawSpectrum>,
    ) -> R<(RaySet, Spectrum)> {
        let fp = format!("{path}.file");
        let full = self.resolve_file(file);
        let shown = full.display().to_string();
        let format = match format {
            Some(RawRayFormat::Tm25) => RayFormat::Tm25,
            Some(RawRayFormat::Zemax) => RayFormat::Zemax,
            Some(RawRayFormat::Text) => RayFormat::Text,
            None => match RayFormat::from_extension(&full) {
                Some(f) => f,
                None => {
                    return self.err(
                        format!("{path}.format"),
                        format!("{shown}: the extension does not say the format; give format: tm25, zemax or text"),
                    );
                }
            },
        };
        let data = crate::device::files::read_capped(&full, ray_file::MAX_RAY_FILE_BYTES)
            .and_then(|bytes| ray_file::parse(&bytes, format))
            .or_else(|e| self.err(&fp, format!("{shown} ({} ray file): {e}", format.name())))?;
        let (set, own) =
            RaySet::new(data, shown.clone()).or_else(|e| self.err(&fp, format!("{shown}: {e}")))?;
        let sp = format!("{path}.spectrum");
        let spectrum = match (own, spectrum) {
            (Some(s), None) => s,
            (None, Some(raw)) => self.spectrum(&sp, raw)?,
            (Some(_), Some(_)) => {
                return self.err(
                    &sp,
                    format!(
                        "{shown} gives the rays' spectrum ({}); leave spectrum out",
                        set.spectral
                    ),
                );
            }
            (None, None) => {
                return self.err(
                    &sp,
                    format!("{shown} carries no spectral data: give the rays' spectrum"),
                );
            }
        };
        let (lo, hi) = spectrum.range();
        if !(WAVELENGTH_NM.contains(&lo) && WAVELENGTH_NM.contains(&hi)) {
            return self.err(
                &fp,
                format!(
                    "{shown}: wavelengths {lo:.1}..{hi:.1} nm reach outside {}..{} nm, where the materials are defined",
                    WAVELENGTH_NM.start(),
                    WAVELENGTH_NM.end()
                ),
            );
        }
        Ok((set, spectrum))
    }

    /// A ray-file source's flux when the device leaves `flux` out: the total
    /// the file's header states, else the sum over its rays; in lumens, over
    /// the efficacy of what is emitted.
    fn file_flux(&self, path: &str, rays: &RaySet, spectrum: &Spectrum) -> R<f64> {
        let total = rays.header_flux.unwrap_or(rays.rays_flux);
        let w = match rays.flux_unit {
            FluxUnit::W => total,
            FluxUnit::Lm => {
                let k = rays
                    .efficacy
                    .unwrap_or_else(|| spectrum.luminous_efficacy());
                if !(k > 0.0) {
                    return self.err(
                        format!("{path}.spectrum"),
                        "the rays carry lumens but the spectrum has no visible light: give flux in w",
                    );
                }
                total / k
            }
        };
        if !(w > 0.0 && w <= MAX_SOURCE_W) {
            return self.err(
                format!("{path}.file"),
                format!("the file's flux, {w:e} W, must lie in (0, {MAX_SOURCE_W:e}] W; give flux"),
            );
        }
        Ok(w)
    }

    /// An emitter's frame: n = direction, t = `up` made orthogonal to it
    /// (default +z, or +y for an emitter facing ±z), s = t × n (the width axis).
    pub(super) fn emitter_frame(&self, path: &str, direction: Vec3, up: Option<Vec3>) -> R<Frame> {
        let n = self.unit(&format!("{path}.direction"), direction)?;
        let up = match up {
            Some(u) => self.unit(&format!("{path}.up"), u)?,
            None if n.z.abs() < 0.9 => DVec3::Z,
            None => DVec3::Y,
        };
        let t = up - up.dot(n) * n;
        if t.length() < 1e-6 {
            return self.err(format!("{path}.up"), "must not be parallel to direction");
        }
        let t = t.normalize();
        Ok(Frame {
            s: t.cross(n),
            t,
            n,
        })
    }

    /// Source polarization as a normalized Stokes vector referred to the
    /// width axis s, with e⊥ = s × n = −up (polarization/mod.rs): a linear
    /// polarization at angle α from s toward up has Q = cos 2α, U = −sin 2α.
    pub(super) fn polarization(&self, path: &str, p: Option<&RawPolarization>) -> R<[f64; 4]> {
        Ok(match p {
            None => [1.0, 0.0, 0.0, 0.0],
            Some(RawPolarization::Named(n)) => match self.choice(path, n).or_else(|_| {
                self.err(path, format!("unknown polarization {n:?}; valid: unpolarized, right_circular, left_circular, {{\"linear_deg\": a}}, {{\"stokes\": [I, Q, U, V]}}"))
            })? {
                RawNamedPolarization::Unpolarized => [1.0, 0.0, 0.0, 0.0],
                RawNamedPolarization::RightCircular => [1.0, 0.0, 0.0, 1.0],
                RawNamedPolarization::LeftCircular => [1.0, 0.0, 0.0, -1.0],
            },
            Some(RawPolarization::Linear(l)) => {
                let a = self.finite(&format!("{path}.linear_deg"), l.linear_deg)?.to_radians();
                [1.0, (2.0 * a).cos(), -(2.0 * a).sin(), 0.0]
            }
            Some(RawPolarization::Stokes(st)) => {
                let v = st.stokes;
                for (i, c) in v.iter().enumerate() {
                    self.finite(&format!("{path}.stokes[{i}]"), *c)?;
                }
                let p = (v[1] * v[1] + v[2] * v[2] + v[3] * v[3]).sqrt();
                if !(v[0] > 0.0) || p > v[0] * (1.0 + 1e-9) {
                    return self.err(format!("{path}.stokes"), "needs I > 0 and I ≥ √(Q² + U² + V²)");
                }
                [1.0, v[1] / v[0], v[2] / v[0], v[3] / v[0]]
            }
        })
    }

    /// The sources, names unique.
    pub(super) fn sources(&self, raw: &[RawSource]) -> R<Vec<Source>> {
        if raw.is_empty() {
            return self.err("sources", "a device needs at least one source");
        }
        let mut seen = HashSet::new();
        let mut sources = Vec::new();
        for (i, s) in raw.iter().enumerate() {
            let src = self.source(&format!("sources[{i}]"), s)?;
            if !seen.insert(src.name.clone()) {
                return self.err(
                    format!("sources[{i}].name"),
                    format!("duplicate source name {:?}", src.name),
                );
            }
            sources.push(src);
        }
        Ok(sources)
    }
}

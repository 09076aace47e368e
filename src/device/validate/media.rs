//! Media and materials: refractive-index models, coefficients (constant or
//! tabulated over wavelength), phase functions, particle media (Mie) and
//! concentration profiles.

use super::*;

impl Ctx {
    pub(super) fn material(&self, path: &str, m: &RawMaterial) -> R<IndexModel> {
        let model = match m {
            RawMaterial::Constant { n } => {
                IndexModel::Constant(self.finite(&format!("{path}.n"), *n)?)
            }
            RawMaterial::Cauchy { a, b_um2, c_um4 } => IndexModel::Cauchy {
                a: self.finite(&format!("{path}.a"), *a)?,
                b: self.finite(&format!("{path}.b_um2"), *b_um2)?,
                c: self.finite(&format!("{path}.c_um4"), *c_um4)?,
            },
            RawMaterial::Sellmeier { b, c_um2 } => {
                if b.is_empty() || b.len() != c_um2.len() {
                    return self.err(path, "b and c_um2 need the same, non-zero number of terms");
                }
                for (i, v) in b.iter().enumerate() {
                    self.finite(&format!("{path}.b[{i}]"), *v)?;
                }
                for (i, v) in c_um2.iter().enumerate() {
                    self.finite(&format!("{path}.c_um2[{i}]"), *v)?;
                }
                IndexModel::Sellmeier {
                    b: b.clone(),
                    c: c_um2.clone(),
                }
            }
        };
        // The index must be physical over the whole visible range.
        for k in 0..=40 {
            let l = 380.0 + 10.0 * k as f64;
            let n = model.n(l);
            if !(n.is_finite() && (1.0..=10.0).contains(&n)) {
                return self.err(
                    path,
                    format!(
                        "refractive index must lie in [1, 10] over 380–780 nm; n({l} nm) = {n}"
                    ),
                );
            }
        }
        Ok(model)
    }

    pub(super) fn coefficient_value(&self, path: &str, v: f64) -> R<f64> {
        let v = self.non_negative(path, v)?;
        if v > MAX_COEFFICIENT {
            return self.err(
                path,
                format!("must be ≤ {MAX_COEFFICIENT:e} /mm, got {v:e}"),
            );
        }
        Ok(v)
    }

    pub(super) fn coefficient(&self, path: &str, c: &RawCoefficient) -> R<Coefficient> {
        match c {
            RawCoefficient::Constant(v) => {
                Ok(Coefficient::Constant(self.coefficient_value(path, *v)?))
            }
            RawCoefficient::Table(t) => {
                if t.lambda_nm.len() < 2 || t.lambda_nm.len() != t.per_mm.len() {
                    return self.err(
                        path,
                        "lambda_nm and per_mm need the same length, at least 2",
                    );
                }
                let mut rows = Vec::new();
                for (i, (&l, &v)) in t.lambda_nm.iter().zip(&t.per_mm).enumerate() {
                    self.positive(&format!("{path}.lambda_nm[{i}]"), l)?;
                    if !WAVELENGTH_NM.contains(&l) {
                        return self.err(
                            format!("{path}.lambda_nm[{i}]"),
                            format!(
                                "{l} nm lies outside {}..{} nm, where the materials are defined",
                                WAVELENGTH_NM.start(),
                                WAVELENGTH_NM.end()
                            ),
                        );
                    }
                    self.coefficient_value(&format!("{path}.per_mm[{i}]"), v)?;
                    if i > 0 && l <= t.lambda_nm[i - 1] {
                        return self.err(
                            format!("{path}.lambda_nm[{i}]"),
                            "wavelengths must be strictly increasing",
                        );
                    }
                    rows.push((l, v));
                }
                Ok(Coefficient::Tabulated(rows))
            }
        }
    }

    pub(super) fn medium(
        &self,
        path: &str,
        name: &str,
        m: &RawMedium,
        lambda_range: (f64, f64),
        material: &dyn Fn(&str, &str) -> R<IndexModel>,
    ) -> R<MediumDef> {
        let sigma_a = match &m.sigma_a {
            Some(c) => self.coefficient(&format!("{path}.sigma_a"), c)?,
            None => Coefficient::Constant(0.0),
        };
        if let Some(p) = &m.particles {
            for (field, present) in [
                ("sigma_s", m.sigma_s.is_some()),
                ("phase", m.phase.is_some()),
            ] {
                if present {
                    return self.err(
                        format!("{path}.{field}"),
                        "not allowed with `particles`: scattering and the phase matrix come from Mie theory (sigma_a, if given, is the host's absorption)",
                    );
                }
            }
            let spec = self.particle_spec(
                &format!("{path}.particles"),
                p,
                sigma_a,
                lambda_range,
                material,
            )?;
            return Ok(MediumDef {
                name: name.to_string(),
                profile: None,
                optics: MediumOptics::Particles(spec),
            });
        }
        let (Some(raw_s), Some(raw_phase)) = (&m.sigma_s, &m.phase) else {
            return self.err(path, "give sigma_s and phase, or particles");
        };
        let sigma_s = self.coefficient(&format!("{path}.sigma_s"), raw_s)?;
        let ppath = format!("{path}.phase");
        let phase = match raw_phase {
            RawPhase::Isotropic => Phase::Isotropic,
            RawPhase::Rayleigh => Phase::Rayleigh,
            RawPhase::HenyeyGreenstein { g } => {
                if !(g.is_finite() && *g > -1.0 && *g < 1.0) {
                    return self.err(
                        format!("{ppath}.g"),
                        format!("must lie in (−1, 1), got {g}"),
                    );
                }
                Phase::HenyeyGreenstein { g: *g }
            }
            RawPhase::Tabulated { theta_deg, p } => {
                Phase::Tabulated(self.angular_table(&ppath, theta_deg, p)?)
            }
        };
        Ok(MediumDef {
            name: name.to_string(),
            profile: None,
            optics: MediumOptics::Given {
                sigma_s,
                sigma_a,
                phase,
            },
        })
    }

    /// Particles checked; their Mie optics are computed when the scene is
    /// built (scene/media.rs).
    pub(super) fn particle_spec(
        &self,
        path: &str,
        p: &RawParticles,
        host_sigma_a: Coefficient,
        (l_min, l_max): (f64, f64),
        material: &dyn Fn(&str, &str) -> R<IndexModel>,
    ) -> R<ParticleSpec> {
        let ipath = format!("{path}.index");
        let index = match &p.index {
            RawParticleIndex::Real(n) => {
                ParticleIndex::Constant(C::new(self.positive(&ipath, *n)?, 0.0))
            }
            RawParticleIndex::Name(s) => ParticleIndex::Material {
                model: material(&ipath, s)?,
                k: 0.0,
            },
            RawParticleIndex::Complex(c) => {
                let n = self.positive(&format!("{ipath}.n"), c.n)?;
                let k = self.non_negative(&format!("{ipath}.k"), c.k)?;
                ParticleIndex::Constant(C::new(n, k))
            }
            RawParticleIndex::Material(mi) => {
                let model = material(&format!("{ipath}.material"), &mi.material)?;
                ParticleIndex::Material {
                    model,
                    k: self.non_negative(&format!("{ipath}.k"), mi.k)?,
                }
            }
        };
        let size = match (p.radius_um, &p.lognormal) {
            (Some(r), None) => {
                let r = self.positive(&format!("{path}.radius_um"), r)?;
                if r > 10_000.0 {
                    return self.err(format!("{path}.radius_um"), "must be ≤ 10000 µm");
                }
                SizeDistribution::Single { radius_um: r }
            }
            (None, Some(ln)) => {
                let median_um =
                    self.positive(&format!("{path}.lognormal.median_um"), ln.median_um)?;
                let sigma = self.positive(&format!("{path}.lognormal.sigma"), ln.sigma)?;
                if sigma > 1.5 || median_um * (4.0 * sigma).exp() > 10_000.0 {
                    return self.err(
                        format!("{path}.lognormal"),
                        "sigma must be ≤ 1.5 and the largest radius (median·e^{4σ}) ≤ 10000 µm",
                    );
                }
                SizeDistribution::LogNormal { median_um, sigma }
            }
            _ => return self.err(path, "give exactly one of radius_um or lognormal"),
        };
        let fv = p.volume_fraction;
        if !(fv.is_finite() && fv > 0.0 && fv < 0.74) {
            return self.err(
                format!("{path}.volume_fraction"),
                format!("must lie in (0, 0.74) (0.74: closest packing of spheres), got {fv}"),
            );
        }
        let host = material(&format!("{path}.host"), &p.host)?;
        let step = match p.lambda_step_nm {
            Some(s) => {
                let s = self.positive(&format!("{path}.lambda_step_nm"), s)?;
                if !(0.1..=100.0).contains(&s) {
                    return self.err(format!("{path}.lambda_step_nm"), "must lie in 0.1..100 nm");
                }
                s
            }
            None => 10.0,
        };
        let lambdas: Vec<f64> = if l_min == l_max {
            vec![l_min]
        } else {
            let a = (l_min / step).floor() * step;
            let n = ((l_max - a) / step).ceil() as usize;
            (0..=n).map(|i| a + step * i as f64).collect()
        };
        Ok(ParticleSpec {
            particles: Particles {
                index,
                size,
                volume_fraction: fv,
                host,
            },
            host_name: p.host.clone(),
            host_sigma_a,
            lambdas,
        })
    }

    /// A concentration profile: {"axis": "x", "from_mm": a, "to_mm": b,
    /// "values": [...]}, multipliers ≥ 0 of σ_s and σ_a over equal cells.
    pub(super) fn profile(&self, path: &str, p: &RawProfile) -> R<crate::media::profile::Profile> {
        let axis = match p.axis {
            RawWorldAxis::X => 0,
            RawWorldAxis::Y => 1,
            RawWorldAxis::Z => 2,
        };
        if !(p.from_mm.is_finite() && p.to_mm.is_finite() && p.to_mm > p.from_mm) {
            return self.err(format!("{path}.to_mm"), "need finite from_mm < to_mm");
        }
        if p.values.is_empty() || p.values.len() > 100_000 {
            return self.err(format!("{path}.values"), "need 1..100000 values");
        }
        if let Some(k) = p
            .values
            .iter()
            .position(|x| !(x.is_finite() && *x >= 0.0 && *x <= 1e6))
        {
            return self.err(
                format!("{path}.values[{k}]"),
                format!("a multiplier must lie in 0..1e6, got {}", p.values[k]),
            );
        }
        Ok(crate::media::profile::Profile {
            axis,
            lo: p.from_mm,
            hi: p.to_mm,
            values: p.values.clone(),
        })
    }

    /// The device's own materials (a name may not shadow a built-in one).
    pub(super) fn user_materials(
        &self,
        raw: &BTreeMap<String, RawMaterial>,
    ) -> R<BTreeMap<String, IndexModel>> {
        let mut user_materials = BTreeMap::new();
        for (name, m) in raw {
            let path = format!("materials.{name}");
            if materials::builtin(name).is_some() {
                return self.err(
                    path,
                    format!("shadows the built-in material {name:?}; choose another name"),
                );
            }
            user_materials.insert(name.clone(), self.material(&path, m)?);
        }
        Ok(user_materials)
    }

    /// A material by name: the device's own, else the built-in library.
    pub(super) fn material_named(
        &self,
        user_materials: &BTreeMap<String, IndexModel>,
        path: &str,
        name: &str,
    ) -> R<IndexModel> {
        if let Some(m) = user_materials.get(name) {
            return Ok(m.clone());
        }
        match materials::builtin(name) {
            Some(m) => Ok(m),
            None => self.err(
                path,
                format!(
                    "no material named {name:?}; known: {}",
                    names(
                        materials::BUILTIN_NAMES
                            .iter()
                            .map(|s| s.to_string())
                            .chain(user_materials.keys().cloned())
                    )
                ),
            ),
        }
    }

    /// Every medium, on the wavelength range the sources emit (Mie tables are
    /// computed there); a particle medium's host must be its bodies' material.
    pub(super) fn media(
        &self,
        raw: &RawDevice,
        sources: &[Source],
        material: &dyn Fn(&str, &str) -> R<IndexModel>,
        medium_names: &[String],
    ) -> R<Vec<MediumDef>> {
        let (mut l_min, mut l_max) = (f64::INFINITY, f64::NEG_INFINITY);
        for src in sources {
            let (a, b) = src.spectrum.range();
            l_min = l_min.min(a);
            l_max = l_max.max(b);
        }
        let mut media = Vec::new();
        for (k, (name, m)) in raw.media.iter().enumerate() {
            let path = format!("media.{name}");
            let mut medium = self.medium(&path, name, m, (l_min, l_max), material)?;
            if let Some(p) = &m.profile {
                medium.profile = Some(self.profile(&format!("{path}.profile"), p)?);
            }
            // A particle medium is defined in its host: bodies must agree.
            if let MediumOptics::Particles(pm) = &medium.optics {
                for (i, b) in raw.bodies.iter().enumerate() {
                    if b.medium.as_deref() == Some(name.as_str())
                        && b.material.as_deref() != Some(pm.host_name.as_str())
                    {
                        return self.err(
                            format!("bodies[{i}].material"),
                            format!(
                                "medium {name:?} is made of particles in {:?}, but this body's material is {:?}",
                                pm.host_name,
                                b.material.as_deref().unwrap_or("(none)")
                            ),
                        );
                    }
                }
            }
            debug_assert_eq!(medium_names[k], *name);
            media.push(medium);
        }
        Ok(media)
    }
}

//! Film stacks over box faces (optics/film.rs): each film's coefficients in
//! range, and a polarizer's transmitted plus reflected fraction ≤ 1 for each
//! polarization (energy conservation, named by field).

use super::*;
use crate::optics::film::{Film, Fraction, Polarizer, Prisms};

/// The most films one stack may hold.
const MAX_FILMS: usize = 16;

impl Ctx {
    /// The films of one face, from the face outward, less those switched
    /// off (`enabled: false`; checked all the same).
    pub(super) fn films(
        &self,
        path: &str,
        raw: &[RawFilm],
        material: &dyn Fn(&str, &str) -> R<IndexModel>,
    ) -> R<Vec<Film>> {
        if raw.is_empty() || raw.len() > MAX_FILMS {
            return self.err(
                path,
                format!("a film stack holds 1..{MAX_FILMS} films, got {}", raw.len()),
            );
        }
        let mut films = Vec::new();
        for (i, f) in raw.iter().enumerate() {
            let film = self.film(&format!("{path}[{i}]"), f, material)?;
            if f.enabled() {
                films.push(film);
            }
        }
        Ok(films)
    }

    fn film(
        &self,
        path: &str,
        f: &RawFilm,
        material: &dyn Fn(&str, &str) -> R<IndexModel>,
    ) -> R<Film> {
        let axis = |v: f64| self.finite(&format!("{path}.axis_deg"), v);
        Ok(match f {
            RawFilm::Measured { btdf, brdf, .. } => self.measured(path, btdf, brdf.as_ref())?,
            RawFilm::Diffuser {
                thickness_mm,
                sigma_s,
                sigma_a,
                g,
                material: m,
                ..
            } => {
                let thickness_mm = self.positive(&format!("{path}.thickness_mm"), *thickness_mm)?;
                if thickness_mm > 10.0 {
                    return self.err(
                        format!("{path}.thickness_mm"),
                        format!("a film is traced as a thin layer: ≤ 10 mm, got {thickness_mm}"),
                    );
                }
                let sigma_s = self.non_negative(&format!("{path}.sigma_s"), *sigma_s)?;
                let sigma_a =
                    self.non_negative(&format!("{path}.sigma_a"), sigma_a.unwrap_or(0.0))?;
                if !(g.is_finite() && g.abs() < 1.0) {
                    return self.err(format!("{path}.g"), format!("must be in (−1, 1), got {g}"));
                }
                let name = m.clone().unwrap_or_else(|| "pc".into());
                let index = material(&format!("{path}.material"), &name)?;
                Film::Diffuser {
                    thickness_mm,
                    sigma_s,
                    sigma_a,
                    g: *g,
                    material: name,
                    index,
                }
            }
            RawFilm::Prism {
                apex_deg,
                pitch_um,
                groove_deg,
                substrate_mm,
                apex_radius_um,
                material: m,
                ..
            } => {
                let shape = [*apex_deg, *pitch_um, *groove_deg];
                let name = m.clone().unwrap_or_else(|| "pc".into());
                self.prisms(path, shape, *substrate_mm, *apex_radius_um, name, material)?
            }
            RawFilm::ReflectivePolarizer {
                axis_deg,
                t_pass,
                r_block,
                r_pass,
                t_block,
                ..
            } => {
                let t_pass = self.fraction(&format!("{path}.t_pass"), t_pass)?;
                let r_block = self.fraction(&format!("{path}.r_block"), r_block)?;
                let r_pass = match r_pass {
                    Some(f) => self.fraction(&format!("{path}.r_pass"), f)?,
                    None => t_pass.complement(),
                };
                let t_block = match t_block {
                    Some(f) => self.fraction(&format!("{path}.t_block"), f)?,
                    None => r_block.complement(),
                };
                let p = Polarizer {
                    axis_deg: axis(*axis_deg)?,
                    t_pass,
                    r_pass,
                    t_block,
                    r_block,
                };
                self.conserves(path, &p)?;
                Film::ReflectivePolarizer(p)
            }
            RawFilm::AbsorbingPolarizer {
                axis_deg,
                t_pass,
                t_block,
                ..
            } => {
                let opt = |name: &str, f: &Option<RawFraction>, default: f64| match f {
                    Some(f) => self.fraction(&format!("{path}.{name}"), f),
                    None => Ok(Fraction::Constant(default)),
                };
                Film::AbsorbingPolarizer(Polarizer {
                    axis_deg: axis(*axis_deg)?,
                    t_pass: opt("t_pass", t_pass, 1.0)?,
                    r_pass: Fraction::Constant(0.0),
                    t_block: opt("t_block", t_block, 0.0)?,
                    r_block: Fraction::Constant(0.0),
                })
            }
        })
    }

    /// A measured film: its BTDF and BRDF files, which together may not send
    /// on more than arrives at any incidence.
    fn measured(&self, path: &str, btdf: &str, brdf: Option<&String>) -> R<Film> {
        let btdf = self.bsdf_file(&format!("{path}.btdf"), btdf)?;
        let brdf = match brdf {
            Some(file) => Some(self.bsdf_file(&format!("{path}.brdf"), file)?),
            None => None,
        };
        // Reflected and transmitted together at most what arrives.
        for deg in 0..90 {
            let a = (deg as f64).to_radians();
            let d = glam::DVec3::new(a.sin(), 0.0, -a.cos());
            let n = glam::DVec3::Z;
            let r = brdf.as_ref().map_or(0.0, |t| t.tis_along(d, n));
            let t = btdf.tis_along(d, n);
            if r + t > 1.0 + 1e-6 {
                return self.err(
                    path,
                    format!("reflects {r:.4} and transmits {t:.4} of the light arriving {deg}° off the normal: more than arrives"),
                );
            }
        }
        Ok(Film::Measured { brdf, btdf })
    }

    /// A prism film: apex, pitch and groove direction `[apex_deg, pitch_um,
    /// groove_deg]`, its substrate, the rounded apex's radius and its material
    /// (looked up last, after the shape's checks).
    fn prisms(
        &self,
        path: &str,
        [apex_deg, pitch_um, groove_deg]: [f64; 3],
        substrate_mm: Option<f64>,
        apex_radius_um: Option<f64>,
        name: String,
        material: &dyn Fn(&str, &str) -> R<IndexModel>,
    ) -> R<Film> {
        let apex_deg = self.finite(&format!("{path}.apex_deg"), apex_deg)?;
        if !(20.0..=160.0).contains(&apex_deg) {
            return self.err(
                format!("{path}.apex_deg"),
                format!("must lie in 20..160°, got {apex_deg}"),
            );
        }
        let pitch_um = self.positive(&format!("{path}.pitch_um"), pitch_um)?;
        if !(1.0..=10_000.0).contains(&pitch_um) {
            return self.err(
                format!("{path}.pitch_um"),
                format!("must lie in 1..10000 µm, got {pitch_um}"),
            );
        }
        let substrate_mm = self.non_negative(
            &format!("{path}.substrate_mm"),
            substrate_mm.unwrap_or(0.125),
        )?;
        if substrate_mm > 10.0 {
            return self.err(
                format!("{path}.substrate_mm"),
                format!("a film is traced as a thin layer: ≤ 10 mm, got {substrate_mm}"),
            );
        }
        // The arc's tangent points stay on the faces above the
        // valleys: ρ cos²(α)/sin(α) < h, i.e. ρ < (p/2)/cos(α).
        let radius_path = format!("{path}.apex_radius_um");
        let apex_radius_um = self.non_negative(&radius_path, apex_radius_um.unwrap_or(0.0))?;
        let largest = 0.5 * pitch_um / (0.5 * apex_deg.to_radians()).cos();
        if apex_radius_um >= largest {
            return self.err(
                radius_path,
                format!(
                    "the rounded apex must meet the faces above the valleys: < {largest:.3} µm for apex {apex_deg}° at pitch {pitch_um} µm, got {apex_radius_um}"
                ),
            );
        }
        Ok(Film::Prism(Prisms {
            apex_deg,
            apex_radius_mm: apex_radius_um * 1e-3,
            pitch_mm: pitch_um * 1e-3,
            groove_deg: self.finite(&format!("{path}.groove_deg"), groove_deg)?,
            substrate_mm,
            index: material(&format!("{path}.material"), &name)?,
            material: name,
        }))
    }

    fn fraction_value(&self, path: &str, v: f64) -> R<f64> {
        if v.is_finite() && (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            self.err(path, format!("must be in [0, 1], got {v}"))
        }
    }

    /// A number in [0, 1], or a table of them over increasing wavelengths.
    pub(super) fn fraction(&self, path: &str, f: &RawFraction) -> R<Fraction> {
        match f {
            RawFraction::Constant(v) => Ok(Fraction::Constant(self.fraction_value(path, *v)?)),
            RawFraction::Table(t) => {
                if t.lambda_nm.len() < 2 || t.lambda_nm.len() != t.values.len() {
                    return self.err(
                        path,
                        "lambda_nm and values need the same length, at least 2",
                    );
                }
                let mut rows = Vec::new();
                for (i, (&l, &v)) in t.lambda_nm.iter().zip(&t.values).enumerate() {
                    let lp = format!("{path}.lambda_nm[{i}]");
                    if !(l.is_finite() && WAVELENGTH_NM.contains(&l)) {
                        return self.err(
                            lp,
                            format!(
                                "{l} nm lies outside {}..{} nm",
                                WAVELENGTH_NM.start(),
                                WAVELENGTH_NM.end()
                            ),
                        );
                    }
                    if i > 0 && l <= t.lambda_nm[i - 1] {
                        return self.err(lp, "wavelengths must be strictly increasing");
                    }
                    rows.push((l, self.fraction_value(&format!("{path}.values[{i}]"), v)?));
                }
                Ok(Fraction::Tabulated(rows))
            }
        }
    }

    /// T + R ≤ 1 for each polarization at every wavelength: both are
    /// piecewise linear, so their breakpoints (and any one wavelength where
    /// both are constant) are where to look.
    fn conserves(&self, path: &str, p: &Polarizer) -> R<()> {
        for (t, r, tn, rn) in [
            (&p.t_pass, &p.r_pass, "t_pass", "r_pass"),
            (&p.t_block, &p.r_block, "t_block", "r_block"),
        ] {
            let mut at = t.breakpoints();
            at.extend(r.breakpoints());
            if at.is_empty() {
                at.push(550.0);
            }
            for l in at {
                let sum = t.at(l) + r.at(l);
                if sum > 1.0 + 1e-12 {
                    return self.err(
                        format!("{path}.{rn}"),
                        format!("{tn} + {rn} = {sum} > 1 at {l} nm: the sheet would create light"),
                    );
                }
            }
        }
        Ok(())
    }
}

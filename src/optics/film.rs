//! Films stacked over a box face (an LCD backlight's diffuser sheet,
//! reflective polarizer, rear absorbing polarizer), listed from the face
//! outward and separated by thin gaps of the ambient. A stack is traced as
//! a layered system at the face's position (transport/films.rs): the films'
//! thicknesses and the gaps (≲ 1 mm) are neglected against the device's
//! size, so a ray leaves the stack where it entered it, with its new
//! direction and polarization.
//!
//! Polarizers are sheets with an axis in the film plane. Angular model (the
//! "projected axis" of a wire grid or a stretched film): a ray along d is
//! split into the field along e_pass, the projection of the axis onto the
//! plane ⊥ d, and along e_block = e_pass × d; each part is transmitted and
//! reflected with the sheet's intensity coefficients for that part,
//! independent of the angle of incidence. A reflected part leaves as the
//! mirror image of the incident field (e → e − 2(e·n)n). The coefficients
//! include the sheet's own surfaces; what is neither transmitted nor
//! reflected is absorbed in the sheet.

use super::IndexModel;
use super::bsdf_table::BsdfTable;

/// A fraction that may vary with wavelength: a number, or a table over λ
/// (nm, strictly increasing; linear between points, held outside them).
#[derive(Clone, Debug, PartialEq)]
pub enum Fraction {
    Constant(f64),
    Tabulated(Vec<(f64, f64)>),
}

impl Fraction {
    pub fn at(&self, lambda_nm: f64) -> f64 {
        match self {
            Fraction::Constant(v) => *v,
            Fraction::Tabulated(t) => crate::spectral::table::interpolate(t, lambda_nm),
        }
    }

    /// 1 − this, point by point.
    pub fn complement(&self) -> Fraction {
        match self {
            Fraction::Constant(v) => Fraction::Constant(1.0 - v),
            Fraction::Tabulated(t) => {
                Fraction::Tabulated(t.iter().map(|&(l, v)| (l, 1.0 - v)).collect())
            }
        }
    }

    /// The wavelengths where it changes slope (none for a constant).
    pub fn breakpoints(&self) -> Vec<f64> {
        match self {
            Fraction::Constant(_) => Vec::new(),
            Fraction::Tabulated(t) => t.iter().map(|p| p.0).collect(),
        }
    }

    fn describe(&self) -> String {
        match self {
            Fraction::Constant(v) => format!("{v}"),
            Fraction::Tabulated(t) => format!("tabulated over {} wavelengths", t.len()),
        }
    }
}

/// A polarizing sheet: its pass axis and the intensity coefficients, each
/// possibly spectral, for the field along the axis and across it.
#[derive(Clone, Debug, PartialEq)]
pub struct Polarizer {
    /// The pass axis, degrees from the face's u axis toward v.
    pub axis_deg: f64,
    pub t_pass: Fraction,
    pub r_pass: Fraction,
    pub t_block: Fraction,
    pub r_block: Fraction,
}

impl Polarizer {
    /// Whether any coefficient varies with wavelength.
    pub fn spectral(&self) -> bool {
        [&self.t_pass, &self.r_pass, &self.t_block, &self.r_block]
            .iter()
            .any(|f| matches!(f, Fraction::Tabulated(_)))
    }

    /// The coefficients at one wavelength.
    #[inline]
    pub fn at(&self, lambda_nm: f64) -> Sheet {
        Sheet {
            t_pass: self.t_pass.at(lambda_nm),
            r_pass: self.r_pass.at(lambda_nm),
            t_block: self.t_block.at(lambda_nm),
            r_block: self.r_block.at(lambda_nm),
        }
    }
}

/// A polarizing sheet's intensity coefficients at one wavelength.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sheet {
    pub t_pass: f64,
    pub r_pass: f64,
    pub t_block: f64,
    pub r_block: f64,
}

impl Sheet {
    /// Transmitted and reflected fractions of unpolarized light.
    pub fn unpolarized(&self) -> (f64, f64) {
        (
            0.5 * (self.t_pass + self.t_block),
            0.5 * (self.r_pass + self.r_block),
        )
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Film {
    /// A diffuser sheet: a layer of its own index (flat surfaces, Fresnel on
    /// both) holding Henyey–Greenstein scatterers, which depolarize.
    Diffuser {
        thickness_mm: f64,
        sigma_s: f64,
        sigma_a: f64,
        g: f64,
        material: String,
        index: IndexModel,
    },
    /// A film measured on a scatterometer: its BRDF (none: it reflects
    /// nothing) and BTDF tables (optics/bsdf_table.rs, θ_out from the normal
    /// on the side the light leaves, Δφ from the straight-through azimuth),
    /// traced as one scattering event at the film (its thickness neglected).
    Measured {
        brdf: Option<BsdfTable>,
        btdf: BsdfTable,
    },
    /// A prism film (BEF): a flat substrate under a periodic array of
    /// straight prisms pointing away from the face, one index throughout,
    /// traced as exact geometry in one period (transport/prism.rs).
    Prism(Prisms),
    /// Transmits the pass polarization, reflects the block one (a DBEF).
    ReflectivePolarizer(Polarizer),
    /// Transmits the pass polarization, absorbs the block one (the LCD's
    /// rear polarizer): r_pass = r_block = 0.
    AbsorbingPolarizer(Polarizer),
}

/// A prism film's geometry: apex angle, pitch, the grooves' direction in
/// the face plane, the flat substrate's thickness, and its index.
#[derive(Clone, Debug, PartialEq)]
pub struct Prisms {
    pub apex_deg: f64,
    /// The apex rounded into a circular arc of this radius, tangent to both
    /// faces (0: sharp).
    pub apex_radius_mm: f64,
    pub pitch_mm: f64,
    /// The grooves' direction, degrees from the face's u axis toward v.
    pub groove_deg: f64,
    pub substrate_mm: f64,
    pub material: String,
    pub index: IndexModel,
}

impl Prisms {
    /// The prisms' height above the substrate: (p/2) / tan(apex/2).
    pub fn height_mm(&self) -> f64 {
        0.5 * self.pitch_mm / (0.5 * self.apex_deg.to_radians()).tan()
    }

    /// The rounded apex in the cross-section (x across one period from the
    /// valley at 0, z up from the valleys), or None where it is sharp.
    pub fn apex_arc(&self) -> Option<ApexArc> {
        let rho = self.apex_radius_mm;
        if rho <= 0.0 {
            return None;
        }
        let (sa, ca) = (0.5 * self.apex_deg.to_radians()).sin_cos();
        // The centre lies on the axis at distance ρ inside both faces:
        // −n_L·c = (p/2) cos α − z_c sin α = ρ.
        let z_c = self.height_mm() - rho / sa;
        Some(ApexArc {
            x_c: 0.5 * self.pitch_mm,
            z_c,
            radius: rho,
            // The tangent points c + ρ n_L, c + ρ n_R: half-width ρ cos α.
            z_tangent: z_c + rho * sa,
            half_width: rho * ca,
        })
    }
}

/// A prism's rounded apex: the arc of the circle (centre (x_c, z_c),
/// radius) above z_tangent, between the tangent points x_c ± half_width.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ApexArc {
    pub x_c: f64,
    pub z_c: f64,
    pub radius: f64,
    pub z_tangent: f64,
    pub half_width: f64,
}

impl ApexArc {
    /// The top of the rounded prism.
    pub fn top(&self) -> f64 {
        self.z_c + self.radius
    }
}

impl Film {
    pub fn polarizer(&self) -> Option<&Polarizer> {
        match self {
            Film::ReflectivePolarizer(s) | Film::AbsorbingPolarizer(s) => Some(s),
            Film::Diffuser { .. } | Film::Prism(_) | Film::Measured { .. } => None,
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Film::Diffuser {
                thickness_mm,
                sigma_s,
                sigma_a,
                g,
                material,
                ..
            } => format!(
                "diffuser ({material}, {thickness_mm} mm, σ_s {sigma_s} /mm, σ_a {sigma_a} /mm, HG g {g})"
            ),
            Film::Measured { brdf, btdf } => format!(
                "measured film (BTDF {}; BRDF {})",
                btdf.describe(),
                brdf.as_ref().map_or("none".into(), |t| t.describe())
            ),
            Film::Prism(p) => format!(
                "prism film ({}, apex {}°{}, pitch {} µm, grooves at {}°)",
                p.material,
                p.apex_deg,
                if p.apex_radius_mm > 0.0 {
                    format!(" rounded to {} µm", p.apex_radius_mm * 1000.0)
                } else {
                    String::new()
                },
                p.pitch_mm * 1000.0,
                p.groove_deg
            ),
            Film::ReflectivePolarizer(s) => format!(
                "reflective polarizer (axis {}°, T_pass {}, R_block {})",
                s.axis_deg,
                s.t_pass.describe(),
                s.r_block.describe()
            ),
            Film::AbsorbingPolarizer(s) => format!(
                "absorbing polarizer (axis {}°, T_pass {}, T_block {})",
                s.axis_deg,
                s.t_pass.describe(),
                s.t_block.describe()
            ),
        }
    }
}

/// A stack as the tracer sees it: the films from the face outward, the
/// face's outward normal, each film's in-plane axis as a vector.
#[derive(Clone, Debug)]
pub struct FilmStack {
    /// The face's name ("guide.+z").
    pub face_name: String,
    pub films: Vec<Film>,
    /// Outward normal of the face (the stack's "up").
    pub normal: glam::DVec3,
    /// One per film: a polarizer's pass axis, a prism film's direction
    /// across its grooves, in the film plane (ZERO for a diffuser).
    pub axes: Vec<glam::DVec3>,
    /// The film whose entering light's polarization is reported: the last
    /// absorbing polarizer (the LCD's rear polarizer), if any.
    pub analysed: Option<usize>,
}

impl FilmStack {
    /// u, v: the face's in-plane axes (unit), which the films' angles refer to.
    pub fn new(
        face_name: String,
        films: Vec<Film>,
        normal: glam::DVec3,
        u: glam::DVec3,
        v: glam::DVec3,
    ) -> FilmStack {
        let axes = films
            .iter()
            .map(|f| {
                let at = |deg: f64| {
                    let a = deg.to_radians();
                    a.cos() * u + a.sin() * v
                };
                match f {
                    Film::ReflectivePolarizer(s) | Film::AbsorbingPolarizer(s) => at(s.axis_deg),
                    Film::Prism(p) => at(p.groove_deg + 90.0),
                    Film::Diffuser { .. } | Film::Measured { .. } => glam::DVec3::ZERO,
                }
            })
            .collect();
        let analysed = films
            .iter()
            .rposition(|f| matches!(f, Film::AbsorbingPolarizer(_)));
        FilmStack {
            face_name,
            films,
            normal,
            axes,
            analysed,
        }
    }

    /// Whether any film acts on polarization.
    pub fn polarizes(&self) -> bool {
        self.films.iter().any(|f| f.polarizer().is_some())
    }
}

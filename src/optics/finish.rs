//! Surface finishes. A `Fresnel` face is a smooth dielectric interface between
//! the regions on either side; the others are opaque and act the same from
//! both sides: `Mirror` reflects specularly with probability ρ, `Lambertian`
//! reflects into the cosine lobe of the incident side with probability ρ,
//! `Absorber` absorbs everything. `Dots` is a Fresnel face printed with white
//! dots: a ray meets a dot with the local coverage (`CoveragePattern`,
//! `pattern` indexes the scene's patterns) and is then reflected like
//! `Lambertian` on its side; elsewhere the face is the bare interface.
//! `Filmed` is a Fresnel face under a film stack (`stack` indexes the
//! scene's stacks, optics/film.rs); the forward pass walks the stack there.

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Finish {
    Fresnel,
    Mirror { reflectance: f64 },
    Lambertian { reflectance: f64 },
    Absorber,
    Dots { reflectance: f64, pattern: u32 },
    Filmed { stack: u32 },
}

impl Finish {
    /// What a ray meets on a dotted face: a dot (Lambertian, ρ) with
    /// probability `coverage` (u uniform in [0, 1)), else the bare interface.
    #[inline]
    pub fn dot_or_bare(reflectance: f64, coverage: f64, u: f64) -> Finish {
        if u < coverage {
            Finish::Lambertian { reflectance }
        } else {
            Finish::Fresnel
        }
    }

    pub fn is_opaque(&self) -> bool {
        !matches!(
            self,
            Finish::Fresnel | Finish::Dots { .. } | Finish::Filmed { .. }
        )
    }

    pub fn describe(&self) -> String {
        match self {
            Finish::Fresnel => "fresnel".into(),
            Finish::Mirror { reflectance } => format!("mirror (R = {reflectance})"),
            Finish::Lambertian { reflectance } => format!("lambertian (R = {reflectance})"),
            Finish::Absorber => "absorber".into(),
            Finish::Dots { reflectance, .. } => {
                format!("printed dots (R = {reflectance}) on fresnel")
            }
            Finish::Filmed { .. } => "fresnel under a film stack".into(),
        }
    }
}

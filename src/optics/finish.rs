//! Surface finishes. A `Fresnel` face is a smooth dielectric interface between
//! the regions on either side; the others are opaque and act the same from
//! both sides: `Mirror` reflects specularly with probability ρ, `Lambertian`
//! reflects into the cosine lobe of the incident side with probability ρ,
//! `Absorber` absorbs everything.

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Finish {
    Fresnel,
    Mirror { reflectance: f64 },
    Lambertian { reflectance: f64 },
    Absorber,
}

impl Finish {
    pub fn is_opaque(&self) -> bool {
        !matches!(self, Finish::Fresnel)
    }

    pub fn describe(&self) -> String {
        match self {
            Finish::Fresnel => "fresnel".into(),
            Finish::Mirror { reflectance } => format!("mirror (R = {reflectance})"),
            Finish::Lambertian { reflectance } => format!("lambertian (R = {reflectance})"),
            Finish::Absorber => "absorber".into(),
        }
    }
}

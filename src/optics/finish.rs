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
//!
//! A reflectance is a number or a table over wavelength (a white reflector
//! sheet falls off below 420 nm): forward rays read it at their own λ; a
//! backward path counts its bounces off each table (a channel beside the
//! media's columns, tally/visibility.rs), and a photon meeting the path's
//! query multiplies in ρ(λ) to that count at its own λ — exact, where a
//! factor carried at the wavelength nodes would ring at a table's kinks.

/// No spectral table: `Reflectance::value` holds at every wavelength.
pub const NO_TABLE: u16 = u16::MAX;

/// A reflectance: a constant, or a table of the scene's
/// (`Scene::reflectances`) with its value at the reference wavelength.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reflectance {
    /// The constant, or the table at LAMBDA_REF (for descriptions and the plan).
    pub value: f64,
    /// The table's index, or NO_TABLE.
    pub table: u16,
}

impl Reflectance {
    pub const fn constant(value: f64) -> Reflectance {
        Reflectance {
            value,
            table: NO_TABLE,
        }
    }

    pub fn is_spectral(&self) -> bool {
        let table = self.table;
        table != NO_TABLE
    }

    /// ρ at λ (nm), the tables being the scene's.
    #[inline]
    pub fn at(&self, tables: &[Vec<(f64, f64)>], lambda_nm: f64) -> f64 {
        let (value, table) = (self.value, self.table);
        if table == NO_TABLE {
            value
        } else {
            crate::spectral::table::interpolate(&tables[table as usize], lambda_nm)
        }
    }
}

impl std::fmt::Display for Reflectance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let value = self.value;
        if self.is_spectral() {
            write!(
                f,
                "tabulated in λ, {value:.4} at {} nm",
                crate::spectral::LAMBDA_REF
            )
        } else {
            write!(f, "{value}")
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Finish {
    Fresnel,
    Mirror {
        reflectance: Reflectance,
    },
    Lambertian {
        reflectance: Reflectance,
    },
    Absorber,
    /// A scattering reflector (ABg or a measured BRDF): `model` indexes the
    /// scene's models (optics/scatter.rs).
    Scatter {
        model: u32,
    },
    Dots {
        reflectance: Reflectance,
        pattern: u32,
    },
    Filmed {
        stack: u32,
    },
}

impl Finish {
    /// What a ray meets on a dotted face: a dot (Lambertian, ρ) with
    /// probability `coverage` (u uniform in [0, 1)), else the bare interface.
    #[inline]
    pub fn dot_or_bare(reflectance: Reflectance, coverage: f64, u: f64) -> Finish {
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
            Finish::Scatter { model } => format!("scatter (model {model})"),
            Finish::Dots { reflectance, .. } => {
                format!("printed dots (R = {reflectance}) on fresnel")
            }
            Finish::Filmed { .. } => "fresnel under a film stack".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_finish_stays_small() {
        // Every intersection copies one (a plain f64 reflectance made it 16).
        assert!(
            std::mem::size_of::<Finish>() <= 24,
            "{}",
            std::mem::size_of::<Finish>()
        );
    }
}

//! The ray state (scalar or Stokes) and the wavelength sampling a run traces with, each with the reason it was chosen.

use serde::Serialize;

/// The ray state the forward pass runs with: a zero-sized scalar state or a
/// Stokes vector (transport/polarization.rs), with the reason it was chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum Polarization {
    Stokes { why: String },
    Scalar { why: String },
}

impl Polarization {
    pub fn is_stokes(&self) -> bool {
        matches!(self, Polarization::Stokes { .. })
    }
}

impl std::fmt::Display for Polarization {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Polarization::Stokes { why } => write!(f, "Stokes vectors ({why})"),
            Polarization::Scalar { why } => write!(f, "scalar ({why})"),
        }
    }
}

/// summary.json keeps its documented keys: `polarized` (bool) and
/// `polarization` (the sentence the plan prints).
impl Serialize for Polarization {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(2))?;
        m.serialize_entry("polarized", &self.is_stokes())?;
        m.serialize_entry("polarization", &self.to_string())?;
        m.end()
    }
}

/// Wavelength sampling: none when every source is one and the same line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Spectral {
    Monochromatic { nm: f64 },
    Sampled,
}

impl std::fmt::Display for Spectral {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Spectral::Monochromatic { nm } => {
                write!(f, "monochromatic {nm} nm (no spectral sampling)")
            }
            Spectral::Sampled => write!(
                f,
                "sampled: one continuous wavelength per ray; face maps also give colour (x, y, u′v′ per cell)"
            ),
        }
    }
}

/// Stored as the sentence the plan prints (summary.json `plan.spectral`).
impl Serialize for Spectral {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

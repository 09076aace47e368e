//! A medium as the device gives it, before anything is computed: its
//! coefficients and phase function, or particles whose Mie optics the scene
//! computes (scene/media.rs) and this file scales into a `Medium`.

use std::sync::Arc;

use super::medium::ParticleMedium;
use super::particles::{ParticleOptics, Particles};
use super::phase::MieTable;
use super::profile::Profile;
use super::{Coefficient, Medium, Phase};

#[derive(Clone, Debug)]
pub struct MediumDef {
    pub name: String,
    /// Concentration varying along an axis (multiplies σ_s and σ_a).
    pub profile: Option<Profile>,
    pub optics: MediumOptics,
}

#[derive(Clone, Debug)]
pub enum MediumOptics {
    Given {
        sigma_s: Coefficient,
        sigma_a: Coefficient,
        phase: Phase,
    },
    Particles(ParticleSpec),
}

/// Particles in a host, and the wavelengths Mie theory is first evaluated at
/// (10 nm apart by default; refined where σ or g is not linear enough).
#[derive(Clone, Debug)]
pub struct ParticleSpec {
    /// At the medium's own volume fraction.
    pub particles: Particles,
    pub host_name: String,
    /// The host's own absorption, added to the particles'.
    pub host_sigma_a: Coefficient,
    pub lambdas: Vec<f64>,
}

/// What Mie theory gives at unit volume fraction: the optics at each node
/// and the phase-matrix table.
pub type UnitTables = (Vec<ParticleOptics>, Arc<MieTable>);

impl ParticleSpec {
    /// The same particles at unit volume fraction: everything Mie gives is
    /// proportional to the number density, so tables are computed for this
    /// and scaled (sweeps over the concentration reuse them).
    pub fn unit(&self) -> Particles {
        Particles {
            volume_fraction: 1.0,
            ..self.particles.clone()
        }
    }

    /// Mie tables at unit volume fraction on refined nodes; None where the
    /// particles do not scatter at all.
    pub fn unit_tables(&self) -> Option<UnitTables> {
        let unit = self.unit();
        // Midpoint checks refine the nodes where σ or g is not linear enough.
        let lambdas = if self.lambdas.len() > 1 {
            unit.refine_nodes(&self.lambdas, 2e-4)
        } else {
            self.lambdas.clone()
        };
        unit.tabulate(&lambdas)
    }

    /// The medium at this volume fraction from the unit tables.
    pub fn medium(&self, name: &str, profile: Option<Profile>, unit: &UnitTables) -> Medium {
        let fv = self.particles.volume_fraction;
        let nodes: Vec<ParticleOptics> = unit
            .0
            .iter()
            .cloned()
            .map(|mut o| {
                o.sigma_s *= fv;
                o.sigma_a *= fv;
                o.number_density *= fv;
                o
            })
            .collect();
        let sigma_s =
            Coefficient::Tabulated(nodes.iter().map(|o| (o.lambda_nm, o.sigma_s)).collect());
        let sigma_a = Coefficient::Tabulated(
            nodes
                .iter()
                .map(|o| (o.lambda_nm, o.sigma_a + self.host_sigma_a.at(o.lambda_nm)))
                .collect(),
        );
        Medium {
            profile,
            name: name.to_string(),
            sigma_s,
            sigma_a,
            phase: Phase::Mie(unit.1.clone()),
            particles: Some(ParticleMedium {
                particles: self.particles.clone(),
                host_name: self.host_name.clone(),
                host_sigma_a: self.host_sigma_a.clone(),
                nodes,
            }),
        }
    }
}

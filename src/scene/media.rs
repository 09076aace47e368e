//! The media of the scene: given coefficients as they are, particle media
//! from Mie theory (computed once per process at unit volume fraction).

use super::cache::Cache;
use crate::device::{Device, DeviceError};
use crate::media::definition::UnitTables;
use crate::media::particles::{ParticleIndex, SizeDistribution};
use crate::media::{Medium, MediumOptics, ParticleSpec};
use crate::optics::IndexModel;

/// What the unit tables depend on.
#[derive(PartialEq)]
struct MieKey {
    index: ParticleIndex,
    size: SizeDistribution,
    host: IndexModel,
    lambdas: Vec<f64>,
}

static MIE: Cache<MieKey, UnitTables> = Cache::new();

fn unit_tables(spec: &ParticleSpec) -> Option<UnitTables> {
    let key = MieKey {
        index: spec.particles.index.clone(),
        size: spec.particles.size.clone(),
        host: spec.particles.host.clone(),
        lambdas: spec.lambdas.clone(),
    };
    if let Some(t) = MIE.get(&key) {
        return Some(t);
    }
    let t = spec.unit_tables()?;
    MIE.put(key, t.clone());
    Some(t)
}

/// Every medium of the device, in its order (`lightguide media` prints these).
pub fn build_media(device: &Device, file: &str) -> Result<Vec<Medium>, DeviceError> {
    device
        .media
        .iter()
        .map(|def| match &def.optics {
            MediumOptics::Given {
                sigma_s,
                sigma_a,
                phase,
            } => Ok(Medium {
                name: def.name.clone(),
                sigma_s: sigma_s.clone(),
                sigma_a: sigma_a.clone(),
                phase: phase.clone(),
                particles: None,
                profile: def.profile.clone(),
            }),
            MediumOptics::Particles(spec) => match unit_tables(spec) {
                Some(t) => Ok(spec.medium(&def.name, def.profile.clone(), &t)),
                None => Err(DeviceError {
                    file: file.to_string(),
                    location: format!("media.{}.particles", def.name),
                    message: "these particles do not scatter (zero Mie scattering)".into(),
                }),
            },
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::media::Coefficient;
    use crate::media::particles::Particles;

    fn spec(volume_fraction: f64, radius_um: f64) -> ParticleSpec {
        ParticleSpec {
            particles: Particles {
                index: ParticleIndex::Constant(num_complex::Complex64::new(1.59, 0.0)),
                size: SizeDistribution::Single { radius_um },
                volume_fraction,
                host: IndexModel::Constant(1.49),
            },
            host_name: "pmma".into(),
            host_sigma_a: Coefficient::Constant(0.0),
            lambdas: vec![550.0],
        }
    }

    #[test]
    fn mie_tables_are_computed_once_per_particle_kind_and_scaled() {
        let (a, b) = (spec(1e-4, 0.31), spec(3e-4, 0.31));
        let (ta, tb) = (unit_tables(&a).unwrap(), unit_tables(&b).unwrap());
        assert!(
            std::sync::Arc::ptr_eq(&ta.1, &tb.1),
            "one table for both fractions"
        );
        let other = unit_tables(&spec(1e-4, 0.32)).unwrap();
        assert!(
            !std::sync::Arc::ptr_eq(&ta.1, &other.1),
            "another radius: another table"
        );
        let (ma, mb) = (a.medium("a", None, &ta), b.medium("b", None, &tb));
        let ratio = mb.sigma_s.at(550.0) / ma.sigma_s.at(550.0);
        assert!(
            (ratio - 3.0).abs() < 1e-12,
            "σ_s ∝ volume fraction: {ratio}"
        );
    }
}

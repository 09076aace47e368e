//! Light sources and emission sampling: LEDs (emitting rectangle, angular
//! pattern, spectrum, rows), measured ray files and collimated beams.

pub mod pattern;
pub mod ray_file;

use std::sync::Arc;

use glam::DVec3;

use crate::geometry::Frame;
use crate::sampling::Rng;
use crate::spectral::Spectrum;
pub use pattern::Pattern;

#[derive(Clone, Debug)]
pub enum Emitter {
    /// Rectangle of `size` (width along `frame.s`, height along `frame.t`),
    /// emitting about `frame.n` with the given pattern.
    Led {
        frame: Frame,
        size: [f64; 2],
        pattern: Pattern,
    },
    /// Collimated along `frame.n` from a disc of `radius` (0: a pencil beam).
    Beam { frame: Frame, radius: f64 },
    /// A measured ray set: the file's x, y, z axes along `frame.s`, `frame.t`,
    /// `frame.n`, its origin at the copy's centre.
    RayFile {
        frame: Frame,
        rays: Arc<ray_file::RaySet>,
    },
}

#[derive(Clone, Debug)]
pub struct Source {
    pub name: String,
    pub emitter: Emitter,
    pub spectrum: Spectrum,
    /// Radiant flux of one emitter (W).
    pub power_w: f64,
    /// Centres of each emitter (one, or an array row).
    pub centers: Vec<DVec3>,
    /// Stokes vector (I = 1) referred to the emitter's width axis `frame.s`
    /// (projected ⊥ each ray), e⊥ = e∥ × d (polarization/mod.rs).
    pub stokes: [f64; 4],
}

impl Source {
    pub fn is_polarized(&self) -> bool {
        self.stokes[1..].iter().any(|&c| c != 0.0)
    }

    /// The frame hint for the Stokes reference of emitted rays.
    pub fn reference_axis(&self) -> DVec3 {
        self.frame().s
    }

    /// The emitter's frame (n: its axis).
    pub fn frame(&self) -> &Frame {
        match &self.emitter {
            Emitter::Led { frame, .. }
            | Emitter::Beam { frame, .. }
            | Emitter::RayFile { frame, .. } => frame,
        }
    }

    /// Luminous efficacy (lm/W) of what the source emits: exact over the
    /// rays when a ray file fixes each ray's wavelength, else the spectrum's.
    pub fn luminous_efficacy(&self) -> f64 {
        match &self.emitter {
            Emitter::RayFile { rays, .. } if rays.efficacy.is_some() => {
                rays.efficacy.unwrap_or(0.0)
            }
            _ => self.spectrum.luminous_efficacy(),
        }
    }
}

/// One emitted ray before it knows its region.
#[derive(Clone, Copy, Debug)]
pub struct Emission {
    pub origin: DVec3,
    pub dir: DVec3,
    pub copy: usize,
    /// The wavelength (nm) when the emitter fixes it (a ray file's ray);
    /// None: sampled from the source's spectrum.
    pub lambda: Option<f64>,
}

impl Source {
    pub fn total_power_w(&self) -> f64 {
        self.power_w * self.centers.len() as f64
    }

    /// Sample an emission point and direction; `u_copy` ∈ [0,1) picks the copy.
    #[inline]
    pub fn sample(&self, u_copy: f64, rng: &mut Rng) -> Emission {
        let copy = ((u_copy * self.centers.len() as f64) as usize).min(self.centers.len() - 1);
        let c = self.centers[copy];
        match &self.emitter {
            Emitter::Led {
                frame,
                size,
                pattern,
            } => {
                let a = (rng.uniform() - 0.5) * size[0];
                let b = (rng.uniform() - 0.5) * size[1];
                let origin = c + frame.s * a + frame.t * b;
                let (cos_t, phi) = pattern.sample(rng);
                Emission {
                    origin,
                    dir: frame.direction(cos_t, phi),
                    copy,
                    lambda: None,
                }
            }
            Emitter::Beam { frame, radius } => {
                let origin = if *radius > 0.0 {
                    let r = radius * rng.uniform().sqrt();
                    let (s, co) = (2.0 * std::f64::consts::PI * rng.uniform()).sin_cos();
                    c + frame.s * (r * co) + frame.t * (r * s)
                } else {
                    c
                };
                Emission {
                    origin,
                    dir: frame.n,
                    copy,
                    lambda: None,
                }
            }
            Emitter::RayFile { frame, rays } => ray_file_emission(frame, rays, c, copy, rng),
        }
    }
}

/// A ray file's emission, kept out of line so that `Source::sample` stays
/// small for the LEDs (measured: 0.15 % fewer instructions on the bare slab
/// than inlined).
#[inline(never)]
fn ray_file_emission(
    frame: &Frame,
    rays: &ray_file::RaySet,
    c: DVec3,
    copy: usize,
    rng: &mut Rng,
) -> Emission {
    let r = rays.sample(rng);
    Emission {
        origin: c + frame.to_world(r.pos.x, r.pos.y, r.pos.z),
        dir: frame.to_world(r.dir.x, r.dir.y, r.dir.z).normalize(),
        copy,
        lambda: r.lambda,
    }
}

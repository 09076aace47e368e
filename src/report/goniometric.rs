//! goniometric.csv: intensity per (θ, φ) bin with standard errors.

use crate::Error;
use crate::device::FarFieldDef;
use crate::run::RunResult;
use crate::tally::{FarFieldBins, Unit};

pub fn csv(
    def: &FarFieldDef,
    bins: &FarFieldBins,
    r: &RunResult,
    k: usize,
) -> Result<Vec<u8>, Error> {
    let mut out = Vec::new();
    let a = def.axis;
    let p = def.phi_zero;
    out.extend_from_slice(
        format!(
            "# far field {:?}: theta from axis ({}, {}, {}), phi from ({}, {}, {}) toward axis x phi_zero; \
             bins centred on theta = j*{} deg (caps at 0 and 180), phi = k*{} deg; intensity = bin flux / bin solid angle; \
             std_err over {} batches\n",
            def.name, a.x, a.y, a.z, p.x, p.y, p.z, def.theta_step_deg, def.phi_step_deg, r.batches
        )
        .as_bytes(),
    );
    {
        let mut w = csv::Writer::from_writer(&mut out);
        let e = |x: csv::Error| Error::Output(format!("goniometric.csv: {x}"));
        w.write_record([
            "theta_deg",
            "phi_deg",
            "intensity_cd",
            "intensity_cd_std_err",
            "intensity_w_per_sr",
            "intensity_w_per_sr_std_err",
            "solid_angle_sr",
        ])
        .map_err(e)?;
        for b in 0..bins.len() {
            let (th, ph) = bins.centre_deg(b);
            let omega = bins.solid_angle(b);
            let lm = r
                .stats
                .get(r.layout.far_field(k, Unit::Lm, b))
                .scaled(1.0 / omega);
            let w_ = r
                .stats
                .get(r.layout.far_field(k, Unit::W, b))
                .scaled(1.0 / omega);
            w.write_record([
                format!("{th}"),
                format!("{ph}"),
                format!("{:.6e}", lm.mean),
                format!("{:.3e}", lm.std_err),
                format!("{:.6e}", w_.mean),
                format!("{:.3e}", w_.std_err),
                format!("{:.6e}", omega),
            ])
            .map_err(e)?;
        }
        w.flush()
            .map_err(|x| Error::Output(format!("goniometric.csv: {x}")))?;
    }
    Ok(out)
}

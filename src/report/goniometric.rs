//! goniometric.csv: intensity per (θ, φ) bin with standard errors.

use crate::Error;
use crate::device::FarFieldDef;
use crate::results::far_field::FarFieldTable;

pub fn csv(def: &FarFieldDef, t: &FarFieldTable) -> Result<Vec<u8>, Error> {
    let mut out = Vec::new();
    let a = def.axis;
    let p = def.phi_zero;
    out.extend_from_slice(
        format!(
            "# far field {:?}: theta from axis ({}, {}, {}), phi from ({}, {}, {}) toward axis x phi_zero; \
             bins centred on theta = j*{} deg (caps at 0 and 180), phi = k*{} deg; intensity = bin flux / bin solid angle; \
             CIE x, y of the bin; Stokes q = Q/I, u = U/I, v = V/I and DoLP referred to e_par = e_theta of the bin centre (phi_zero at the caps), e_perp = e_par x d \
             (zero when polarization is not traced); empty cells: some batch had no light in the bin; std_err over {} batches\n",
            def.name, a.x, a.y, a.z, p.x, p.y, p.z, def.theta_step_deg, def.phi_step_deg, t.batches
        )
        .as_bytes(),
    );
    {
        let mut w = csv::Writer::from_writer(&mut out);
        let e = |x: csv::Error| Error::csv("goniometric.csv", x);
        w.write_record([
            "theta_deg",
            "phi_deg",
            "intensity_cd",
            "intensity_cd_std_err",
            "intensity_w_per_sr",
            "intensity_w_per_sr_std_err",
            "solid_angle_sr",
            "cie_x",
            "cie_x_std_err",
            "cie_y",
            "cie_y_std_err",
            "stokes_q",
            "stokes_q_std_err",
            "stokes_u",
            "stokes_u_std_err",
            "stokes_v",
            "stokes_v_std_err",
            "dolp",
            "dolp_std_err",
        ])
        .map_err(e)?;
        for b in &t.bins {
            let (lm, w_) = (b.intensity_cd, b.intensity_w_per_sr);
            w.write_record([
                format!("{}", b.theta_deg),
                format!("{}", b.phi_deg),
                format!("{:.6e}", lm.mean),
                format!("{:.3e}", lm.std_err),
                format!("{:.6e}", w_.mean),
                format!("{:.3e}", w_.std_err),
                format!("{:.6e}", b.solid_angle_sr),
                fmt_xy(b.x.mean),
                fmt_xy(b.x.std_err),
                fmt_xy(b.y.mean),
                fmt_xy(b.y.std_err),
                fmt_xy(b.q.mean),
                fmt_xy(b.q.std_err),
                fmt_xy(b.u.mean),
                fmt_xy(b.u.std_err),
                fmt_xy(b.v.mean),
                fmt_xy(b.v.std_err),
                fmt_xy(b.dolp.mean),
                fmt_xy(b.dolp.std_err),
            ])
            .map_err(e)?;
        }
        w.flush().map_err(|x| Error::csv("goniometric.csv", x))?;
    }
    Ok(out)
}

/// Chromaticity cell: empty where some batch had no light in the bin.
fn fmt_xy(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.6}")
    } else {
        String::new()
    }
}

/// colour_over_angle.csv: CIE x, y (± SE) and CCT per θ ring (all φ together).
pub fn colour_csv(def: &FarFieldDef, t: &FarFieldTable) -> Result<Vec<u8>, Error> {
    let mut out = format!(
        "# colour over angle, far field {:?}: CIE 1931 2° chromaticity of the flux in each theta ring (all phi); \
         empty where some batch had no light there; CCT by the nearest Planckian point in CIE 1960 uv\n",
        def.name
    )
    .into_bytes();
    {
        let mut w = csv::Writer::from_writer(&mut out);
        let e = |x: csv::Error| Error::csv("colour_over_angle.csv", x);
        w.write_record([
            "theta_deg",
            "flux_lm",
            "cie_x",
            "cie_x_std_err",
            "cie_y",
            "cie_y_std_err",
            "cct_k",
            "duv",
        ])
        .map_err(e)?;
        for ring in &t.rings {
            let (x, y, cct) = (ring.x, ring.y, ring.cct);
            w.write_record([
                format!("{}", ring.theta_deg),
                format!("{:.6e}", ring.flux_lm),
                fmt_xy(x.mean),
                fmt_xy(x.std_err),
                fmt_xy(y.mean),
                fmt_xy(y.std_err),
                cct.map_or(String::new(), |c| format!("{:.1}", c.cct_k)),
                cct.map_or(String::new(), |c| format!("{:.5}", c.duv)),
            ])
            .map_err(e)?;
        }
        w.flush()
            .map_err(|x| Error::csv("colour_over_angle.csv", x))?;
    }
    Ok(out)
}

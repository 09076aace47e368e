//! A face's luminance against viewing angle: CSV of both planes (luminance,
//! u′, v′ and Δu′v′ from the normal, each ± SE) and a plot of the luminance
//! (the curves themselves are results/viewing.rs).

use super::xy_plot::{XySeries, xy_png};
use crate::Error;
use crate::results::viewing::{PlaneCurve, ViewingAngle};

pub fn csv(v: &ViewingAngle, batches: u32) -> Result<Vec<u8>, Error> {
    let mut out = format!(
        "# luminance of face {} against viewing angle (θ from its outward normal; negative θ on the half-plane at phi_deg[0]); horizontal: the plane of phi_zero, vertical: the plane ⊥ it; {}; std_err over {batches} batches\n",
        v.face, v.method
    )
    .into_bytes();
    {
        let mut w = csv::Writer::from_writer(&mut out);
        let e = |x: csv::Error| Error::Output(format!("viewing-angle CSV: {x}"));
        w.write_record([
            "plane",
            "theta_deg",
            "luminance_cd_m2",
            "luminance_cd_m2_std_err",
            "u_prime",
            "u_prime_std_err",
            "v_prime",
            "v_prime_std_err",
            "duv_from_normal",
            "duv_from_normal_std_err",
        ])
        .map_err(e)?;
        let num = |x: f64| {
            if x.is_finite() {
                format!("{x:.6e}")
            } else {
                String::new()
            }
        };
        for (name, c) in [("horizontal", &v.horizontal), ("vertical", &v.vertical)] {
            for (i, t) in c.theta_deg.iter().enumerate() {
                let mut row = vec![name.to_string(), format!("{t}")];
                for x in [
                    c.luminance_cd_m2[i],
                    c.u_prime[i],
                    c.v_prime[i],
                    c.duv_from_normal[i],
                ] {
                    row.push(num(x.mean));
                    row.push(num(x.std_err));
                }
                w.write_record(&row).map_err(e)?;
            }
        }
        w.flush()
            .map_err(|x| Error::Output(format!("viewing-angle CSV: {x}")))?;
    }
    Ok(out)
}

fn series(name: &str, c: &PlaneCurve) -> XySeries {
    XySeries {
        name: name.into(),
        points: c
            .theta_deg
            .iter()
            .zip(&c.luminance_cd_m2)
            .map(|(t, l)| (*t, l.mean, l.std_err))
            .collect(),
    }
}

pub fn png(device_name: &str, v: &ViewingAngle) -> Result<Vec<u8>, Error> {
    xy_png(
        &format!(
            "{device_name}: luminance of {} against viewing angle",
            v.face
        ),
        "viewing angle θ (°)",
        "luminance (cd/m², face average)",
        false,
        &[
            series("horizontal", &v.horizontal),
            series("vertical", &v.vertical),
        ],
    )
}

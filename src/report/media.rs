//! What each medium amounts to per wavelength: the table behind
//! `lightguide media` (text or JSON).

use crate::results::media::MediumReport;

pub fn media_text(reports: &[MediumReport]) -> String {
    let mut s = String::new();
    if reports.is_empty() {
        s.push_str("no media\n");
    }
    for r in reports {
        s.push_str(&format!("medium {:?}: {} phase function", r.name, r.phase));
        if let (Some(h), Some(fv), Some(rad)) = (&r.host, r.volume_fraction, r.median_radius_um) {
            s.push_str(&format!(
                ", particles r = {rad} µm at volume fraction {fv:e} ({} %) in {h}",
                fv * 100.0
            ));
        }
        s.push('\n');
        s.push_str("  λ nm   σ_s 1/mm    σ_a 1/mm    σ_t 1/mm    albedo    g        mfp mm");
        let particles = r
            .rows
            .first()
            .is_some_and(|x| x.number_density_per_mm3.is_some());
        if particles {
            s.push_str("      N 1/mm³     x        m");
        }
        s.push('\n');
        for row in &r.rows {
            s.push_str(&format!(
                "  {:5.1}  {:.4e}  {:.4e}  {:.4e}  {:.5}  {:.5}  {:.4e}",
                row.lambda_nm,
                row.sigma_s_per_mm,
                row.sigma_a_per_mm,
                row.sigma_t_per_mm,
                row.albedo,
                row.g,
                row.mean_free_path_mm
            ));
            if let (Some(n), Some(x), Some(m)) = (
                row.number_density_per_mm3,
                row.size_parameter,
                row.relative_index,
            ) {
                s.push_str(&format!("  {n:.4e}  {x:7.3}  {:.5}{:+.2e}i", m[0], m[1]));
            }
            s.push('\n');
        }
    }
    s
}

//! Goniometric data as lighting engineers exchange it: IES LM-63-2002 and
//! EULUMDAT (.ldt), written from a far-field observer. The readers and the
//! C-γ table itself live in src/photometry.rs (an LED takes its pattern from one).
//!
//! C-γ convention (Type C photometry): γ = 0 is the observer axis (the
//! luminaire's nadir: for a panel, the emitting face's outward normal), γ
//! runs to 180°; C-planes turn counter-clockwise seen from above the
//! luminaire (from −axis looking along +axis), C0 along `phi_zero`. Seen from
//! above, counter-clockwise runs from phi_zero toward −(axis × phi_zero), so
//! C = (360° − φ) mod 360°. Bin centres are the grid points (γ_j = jΔθ,
//! C_k = kΔφ); intensities are the bin averages in cd (absolute photometry).

use crate::device::{Device, FarFieldDef, Shape};
use crate::geometry::BoxFace;
use crate::photometry::Photometry;

/// Luminous opening (width along C90, length along C0) in mm, for a box face.
fn opening_mm(device: &Device, def: &FarFieldDef) -> (f64, f64) {
    if let Some(f) = device.emitting_face {
        if let Shape::Box(b) = &device.bodies[f.body].shape {
            let n = BoxFace::ALL[f.local].normal();
            let s = b.size();
            let size = s - s * n.abs(); // zero along the face normal
            let len = size.dot(def.phi_zero.abs());
            let wid = size.dot(def.axis.cross(def.phi_zero).abs());
            return (wid, len);
        }
    }
    (0.0, 0.0)
}

fn push_values(out: &mut String, values: impl Iterator<Item = String>) {
    let mut line = String::new();
    for v in values {
        if line.len() + v.len() + 1 > 78 {
            out.push_str(line.trim_end());
            out.push('\n');
            line.clear();
        }
        line.push_str(&v);
        line.push(' ');
    }
    if !line.is_empty() {
        out.push_str(line.trim_end());
        out.push('\n');
    }
}

/// IES LM-63-2002, Type C, absolute photometry (lumens per lamp = −1), units metres.
pub fn ies(
    device: &Device,
    def: &FarFieldDef,
    p: &Photometry,
    emitted_lm: f64,
    input_w: f64,
) -> String {
    let (wid, len) = opening_mm(device, def);
    let mut s = String::new();
    s.push_str("IESNA:LM-63-2002\n");
    s.push_str(&format!(
        "[TEST] lightguide {} Monte Carlo simulation\n",
        env!("CARGO_PKG_VERSION")
    ));
    s.push_str("[TESTLAB] lightguide (simulated)\n");
    s.push_str(&format!("[ISSUEDATE] {}\n", issue_date().ies));
    s.push_str("[MANUFAC] lightguide\n");
    s.push_str(&format!("[LUMINAIRE] {}\n", device.name));
    s.push_str(&format!(
        "[LAMP] sources emitting {emitted_lm:.4} lm (absolute photometry)\n"
    ));
    s.push_str(&format!(
        "[OTHER] far field {:?}; gamma 0 along the observer axis; C = 360 - phi\n",
        def.name
    ));
    s.push_str("TILT=NONE\n");
    s.push_str(&format!(
        "1 -1 1 {} {} 1 2 {:.6} {:.6} 0\n",
        p.gamma_deg.len(),
        p.c_deg.len(),
        wid * 1e-3,
        len * 1e-3
    ));
    s.push_str(&format!("1 1 {input_w:.6}\n"));
    push_values(&mut s, p.gamma_deg.iter().map(|g| format!("{g}")));
    push_values(&mut s, p.c_deg.iter().map(|c| format!("{c}")));
    for row in &p.cd {
        push_values(&mut s, row.iter().map(|v| format!("{v:.6e}")));
    }
    s
}

/// The date a photometric file is issued, UTC: today, or the day of
/// `SOURCE_DATE_EPOCH` (seconds since 1970) when set, the reproducible-builds
/// convention for byte-identical reruns.
pub struct IssueDate {
    /// LM-63 style, "15-DEC-2026".
    pub ies: String,
    /// ISO 8601, "2026-12-15".
    pub iso: String,
}

pub fn issue_date() -> IssueDate {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|v| v.trim().parse::<i64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs() as i64)
        });
    // Civil date from days since 1970-01-01 (H. Hinnant, "chrono-Compatible
    // Low-Level Date Algorithms", days_from_civil inverted).
    let z = secs.div_euclid(86_400) + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    const MONTHS: [&str; 12] = [
        "JAN", "FEB", "MAR", "APR", "MAY", "JUN", "JUL", "AUG", "SEP", "OCT", "NOV", "DEC",
    ];
    IssueDate {
        ies: format!("{d:02}-{}-{y}", MONTHS[(m - 1) as usize]),
        iso: format!("{y}-{m:02}-{d:02}"),
    }
}

/// EULUMDAT, no symmetry (Isym 0, so Ityp 3: "point source with any other
/// symmetry"), intensities in cd/klm of the lamp flux. `file_name` is the
/// name it is written under (its line 11).
pub fn ldt(
    device: &Device,
    def: &FarFieldDef,
    file_name: &str,
    p: &Photometry,
    emitted_lm: f64,
    input_w: f64,
    cct_k: Option<f64>,
) -> String {
    let (wid, len) = opening_mm(device, def);
    // EULUMDAT lists Mc planes 0..360−Δc (no repeated 360).
    let mc = p.c_deg.len() - 1;
    let ng = p.gamma_deg.len();
    let far_lm = p.flux_lm();
    let down: f64 = {
        let half = Photometry {
            gamma_deg: p.gamma_deg.iter().copied().filter(|&g| g <= 90.0).collect(),
            c_deg: p.c_deg.clone(),
            cd: p
                .cd
                .iter()
                .map(|r| r[..p.gamma_deg.iter().filter(|&&g| g <= 90.0).count()].to_vec())
                .collect(),
        };
        half.flux_lm()
    };
    let mut s = String::new();
    let line = |s: &mut String, v: String| {
        s.push_str(&v);
        s.push_str("\r\n");
    };
    line(
        &mut s,
        format!("lightguide {} simulation", env!("CARGO_PKG_VERSION")),
    );
    line(&mut s, "3".into()); // Ityp: point source with any other symmetry (Isym 0 below)
    line(&mut s, "0".into()); // Isym: no symmetry, all Mc planes given
    line(&mut s, format!("{mc}"));
    line(&mut s, format!("{}", def.phi_step_deg));
    line(&mut s, format!("{ng}"));
    line(&mut s, format!("{}", def.theta_step_deg));
    line(&mut s, format!("far field {}", def.name));
    line(&mut s, device.name.clone());
    line(&mut s, device.name.clone());
    line(&mut s, file_name.to_string());
    line(
        &mut s,
        format!("{} lightguide (simulated)", issue_date().iso),
    );
    line(&mut s, format!("{len:.1}"));
    line(&mut s, format!("{wid:.1}"));
    line(&mut s, "0".into());
    line(&mut s, format!("{len:.1}"));
    line(&mut s, format!("{wid:.1}"));
    for _ in 0..4 {
        line(&mut s, "0".into());
    }
    line(
        &mut s,
        format!(
            "{:.2}",
            if far_lm > 0.0 {
                100.0 * down / far_lm
            } else {
                0.0
            }
        ),
    );
    line(
        &mut s,
        format!(
            "{:.2}",
            if emitted_lm > 0.0 {
                100.0 * far_lm / emitted_lm
            } else {
                0.0
            }
        ),
    );
    line(&mut s, "1".into()); // conversion factor
    line(&mut s, "0".into()); // tilt
    line(&mut s, "1".into()); // one lamp set
    line(&mut s, "1".into());
    line(&mut s, "LED (simulated sources)".into());
    line(&mut s, format!("{emitted_lm:.4}"));
    line(&mut s, cct_k.map_or("0".into(), |t| format!("{t:.0}")));
    line(&mut s, "0".into()); // CRI: not computed
    line(&mut s, format!("{input_w:.4}"));
    for _ in 0..10 {
        line(&mut s, "0".into()); // direct ratios: not computed
    }
    for c in &p.c_deg[..mc] {
        line(&mut s, format!("{c}"));
    }
    for g in &p.gamma_deg {
        line(&mut s, format!("{g}"));
    }
    let k = if emitted_lm > 0.0 {
        1000.0 / emitted_lm
    } else {
        0.0
    };
    for row in &p.cd[..mc] {
        for v in row {
            line(&mut s, format!("{:.6e}", v * k));
        }
    }
    s
}

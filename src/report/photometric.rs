//! Goniometric data as lighting engineers exchange it: IES LM-63-2002 and
//! EULUMDAT (.ldt), written from a far-field observer, and read back (the
//! readers also let an LED take its pattern from an IES file).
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
use crate::run::RunResult;
use crate::tally::{FarFieldBins, Unit};

/// A C-γ intensity table in candela.
#[derive(Clone, Debug, PartialEq)]
pub struct Photometry {
    pub gamma_deg: Vec<f64>,
    pub c_deg: Vec<f64>,
    /// cd[c][gamma]
    pub cd: Vec<Vec<f64>>,
}

impl Photometry {
    /// From a far-field observer's tallies: C planes 0..360 (step Δφ, 360
    /// repeating 0) and γ 0..180.
    pub fn from_far_field(
        def: &FarFieldDef,
        bins: &FarFieldBins,
        r: &RunResult,
        k: usize,
    ) -> Photometry {
        let gamma_deg: Vec<f64> = (0..bins.n_theta)
            .map(|j| j as f64 * def.theta_step_deg)
            .collect();
        let c_deg: Vec<f64> = (0..=bins.n_phi)
            .map(|c| c as f64 * def.phi_step_deg)
            .collect();
        let cd = (0..=bins.n_phi)
            .map(|c| {
                // C = 360 − φ: the φ bin index for C-plane c.
                let kphi = (bins.n_phi - c % bins.n_phi) % bins.n_phi;
                (0..bins.n_theta)
                    .map(|j| {
                        let b = j * bins.n_phi + kphi;
                        r.stats.get(r.layout.far_field(k, Unit::Lm, b)).mean / bins.solid_angle(b)
                    })
                    .collect()
            })
            .collect();
        Photometry {
            gamma_deg,
            c_deg,
            cd,
        }
    }

    /// Luminous flux by integrating I over the sphere (trapezoid in γ and C).
    pub fn flux_lm(&self) -> f64 {
        let mut total = 0.0;
        for c in 0..self.c_deg.len() - 1 {
            let dc = (self.c_deg[c + 1] - self.c_deg[c]).to_radians();
            for j in 0..self.gamma_deg.len() - 1 {
                let (g0, g1) = (
                    self.gamma_deg[j].to_radians(),
                    self.gamma_deg[j + 1].to_radians(),
                );
                let i = 0.25
                    * (self.cd[c][j]
                        + self.cd[c][j + 1]
                        + self.cd[c + 1][j]
                        + self.cd[c + 1][j + 1]);
                total += i * (g0.cos() - g1.cos()) * dc;
            }
        }
        total
    }

    /// I(γ) averaged over the C planes (the last plane repeats the first).
    pub fn mean_over_c(&self) -> Vec<f64> {
        let n = if self.c_deg.len() > 1
            && (self.c_deg[self.c_deg.len() - 1] - self.c_deg[0] - 360.0).abs() < 1e-9
        {
            self.c_deg.len() - 1
        } else {
            self.c_deg.len()
        };
        (0..self.gamma_deg.len())
            .map(|j| (0..n).map(|c| self.cd[c][j]).sum::<f64>() / n as f64)
            .collect()
    }
}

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

/// Why a photometric file could not be read.
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError(pub String);

impl std::fmt::Display for ParseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Read an IES LM-63 file (1995/2002/2019 headers; TILT=NONE only).
pub fn parse_ies(text: &str) -> Result<Photometry, ParseError> {
    let err = |m: &str| ParseError(m.to_string());
    let mut lines = text.lines();
    let mut rest = String::new();
    let mut found_tilt = false;
    for line in lines.by_ref() {
        let t = line.trim();
        if let Some(v) = t.strip_prefix("TILT=") {
            if v.trim() != "NONE" {
                return Err(err("only TILT=NONE is supported"));
            }
            found_tilt = true;
            break;
        }
    }
    if !found_tilt {
        return Err(err("no TILT= line: not an IES LM-63 file"));
    }
    for line in lines {
        rest.push_str(line);
        rest.push(' ');
    }
    let nums: Vec<f64> = rest
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| ParseError(format!("not a number: {t:?}")))
        })
        .collect::<Result<_, _>>()?;
    if nums.len() < 13 {
        return Err(err("truncated header"));
    }
    let mult = nums[2];
    let (nv, nh) = (nums[3] as usize, nums[4] as usize);
    if nums[5] != 1.0 {
        return Err(err("only Type C photometry is supported"));
    }
    if nv < 2 || nh < 1 || nv > 100_000 || nh > 100_000 {
        return Err(err("bad angle counts"));
    }
    let body = &nums[13..];
    if body.len() < nv + nh + nv * nh {
        return Err(err("fewer values than the angle counts need"));
    }
    let gamma_deg = body[..nv].to_vec();
    let c_deg = body[nv..nv + nh].to_vec();
    let cd = (0..nh)
        .map(|h| {
            body[nv + nh + h * nv..nv + nh + (h + 1) * nv]
                .iter()
                .map(|v| v * mult)
                .collect()
        })
        .collect();
    Ok(Photometry {
        gamma_deg,
        c_deg,
        cd,
    })
}

/// EULUMDAT, no symmetry (Isym 0), intensities in cd/klm of the lamp flux.
pub fn ldt(
    device: &Device,
    def: &FarFieldDef,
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
    line(&mut s, "1".into()); // Ityp: point source
    line(&mut s, "0".into()); // Isym: no symmetry
    line(&mut s, format!("{mc}"));
    line(&mut s, format!("{}", def.phi_step_deg));
    line(&mut s, format!("{ng}"));
    line(&mut s, format!("{}", def.theta_step_deg));
    line(&mut s, format!("far field {}", def.name));
    line(&mut s, device.name.clone());
    line(&mut s, device.name.clone());
    line(&mut s, format!("{}.ldt", device.name));
    line(&mut s, "simulated".into());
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

/// Read an EULUMDAT file written with Isym 0 (any Mc, Ng); returns cd
/// (absolute, from the lamp flux) with the C = 360 plane appended.
pub fn parse_ldt(text: &str) -> Result<Photometry, ParseError> {
    let lines: Vec<&str> = text.lines().map(|l| l.trim()).collect();
    let get = |i: usize| {
        lines
            .get(i)
            .copied()
            .ok_or_else(|| ParseError(format!("truncated at line {}", i + 1)))
    };
    let num = |i: usize| -> Result<f64, ParseError> {
        get(i)?
            .parse::<f64>()
            .map_err(|_| ParseError(format!("line {}: not a number", i + 1)))
    };
    if num(2)? != 0.0 {
        return Err(ParseError("only Isym = 0 is read".into()));
    }
    let mc = num(3)? as usize;
    let ng = num(5)? as usize;
    let n_sets = num(25)? as usize;
    let mut i = 26;
    let mut lamp_lm = 0.0;
    for _ in 0..n_sets {
        lamp_lm += num(i + 2)?;
        i += 6;
    }
    i += 10;
    let c_deg: Vec<f64> = (0..mc).map(|k| num(i + k)).collect::<Result<_, _>>()?;
    i += mc;
    let gamma_deg: Vec<f64> = (0..ng).map(|k| num(i + k)).collect::<Result<_, _>>()?;
    i += ng;
    let k = lamp_lm / 1000.0;
    let mut cd: Vec<Vec<f64>> = (0..mc)
        .map(|c| {
            (0..ng)
                .map(|g| num(i + c * ng + g).map(|v| v * k))
                .collect::<Result<_, _>>()
        })
        .collect::<Result<_, _>>()?;
    let mut c_full = c_deg.clone();
    c_full.push(360.0);
    cd.push(cd[0].clone());
    Ok(Photometry {
        gamma_deg,
        c_deg: c_full,
        cd,
    })
}

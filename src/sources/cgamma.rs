//! C-γ intensity tables (Type C photometry) and the readers of the files
//! that carry them, IES LM-63 and EULUMDAT: an LED's measured pattern comes
//! from one, and the far-field writers in report/photometric.rs produce them.

/// A C-γ intensity table in candela.
#[derive(Clone, Debug, PartialEq)]
pub struct Photometry {
    pub gamma_deg: Vec<f64>,
    pub c_deg: Vec<f64>,
    /// cd[c][gamma]
    pub cd: Vec<Vec<f64>>,
}

impl Photometry {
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

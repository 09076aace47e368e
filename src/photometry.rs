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

impl Photometry {
    /// The table over the whole circle, C = 0 … 360° (360 repeating 0), from
    /// the C ranges LM-63 files use for symmetric luminaires: one plane
    /// (rotational symmetry), 0–90 (symmetric in each quadrant), 0–180
    /// (bilateral about the C0–C180 plane), or 0–360 already.
    pub fn full_circle(&self) -> Result<Photometry, ParseError> {
        let err = |m: String| ParseError(m);
        let c = &self.c_deg;
        let (first, last) = (c[0], c[c.len() - 1]);
        if first != 0.0 {
            return Err(err(format!(
                "C-planes start at {first}°; only ranges starting at 0 are read"
            )));
        }
        let at = |k: usize| self.cd[k].clone();
        // Mirror C ↦ m − C: the planes strictly between the range's end and m.
        let mirror = |c_deg: &mut Vec<f64>, cd: &mut Vec<Vec<f64>>, m: f64| {
            let n = c_deg.len();
            for k in (0..n - 1).rev() {
                c_deg.push(m - c_deg[k]);
                cd.push(cd[k].clone());
            }
        };
        let (mut c_deg, mut cd): (Vec<f64>, Vec<Vec<f64>>) =
            (c.clone(), (0..c.len()).map(at).collect());
        if c.len() == 1 {
            // Rotational symmetry: the one plane everywhere.
            c_deg = vec![0.0, 360.0];
            cd = vec![at(0), at(0)];
        } else if (last - 90.0).abs() < 1e-9 {
            mirror(&mut c_deg, &mut cd, 180.0);
            mirror(&mut c_deg, &mut cd, 360.0);
        } else if (last - 180.0).abs() < 1e-9 {
            mirror(&mut c_deg, &mut cd, 360.0);
        } else if (last - 360.0).abs() > 1e-9 {
            return Err(err(format!(
                "C-planes end at {last}°; expected 0 (rotational), 90, 180 or 360"
            )));
        }
        Ok(Photometry {
            gamma_deg: self.gamma_deg.clone(),
            c_deg,
            cd,
        })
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

/// Read an EULUMDAT file (any Isym: the planes a symmetric file leaves out
/// are filled in by its symmetry); returns cd (absolute, from the lamp flux)
/// on all Mc planes with the C = 360 plane appended.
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
    let isym = num(2)?;
    let mc = num(3)? as usize;
    if !(1..=100_000).contains(&mc) {
        return Err(ParseError(format!("line 4: Mc = {mc} C-planes")));
    }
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
    // Which planes the file stores (EN 13032-1 / EULUMDAT Isym), and the
    // stored angle that stands for any C.
    let (first, stored) = match isym as i64 {
        0 => (0, mc),
        1 => (0, 1),
        2 => (0, mc / 2 + 1),
        3 => (mc / 4, mc / 2 + 1),
        4 => (0, mc / 4 + 1),
        _ => return Err(ParseError(format!("line 3: Isym {isym} is not 0–4"))),
    };
    let represent = |c: f64| -> f64 {
        let c = c.rem_euclid(360.0);
        match isym as i64 {
            1 => 0.0,
            2 if c > 180.0 => 360.0 - c,
            3 if c < 90.0 => 180.0 - c,
            3 if c > 270.0 => 540.0 - c,
            4 if c > 270.0 => 360.0 - c,
            4 if c > 180.0 => c - 180.0,
            4 if c > 90.0 => 180.0 - c,
            _ => c,
        }
    };
    let planes: Vec<Vec<f64>> = (0..stored)
        .map(|p| {
            (0..ng)
                .map(|g| num(i + p * ng + g).map(|v| v * k))
                .collect::<Result<_, _>>()
        })
        .collect::<Result<_, _>>()?;
    let mut cd: Vec<Vec<f64>> = Vec::with_capacity(mc + 1);
    for &c in &c_deg {
        let want = represent(c);
        let p = (first..first + stored)
            .position(|q| c_deg.get(q).is_some_and(|&x| (x - want).abs() < 1e-6))
            .ok_or_else(|| {
                ParseError(format!(
                    "Isym {isym}: no stored plane for C = {c}° (its image {want}°)"
                ))
            })?;
        cd.push(planes[p].clone());
    }
    let mut c_full = c_deg.clone();
    c_full.push(360.0);
    cd.push(cd[0].clone());
    Ok(Photometry {
        gamma_deg,
        c_deg: c_full,
        cd,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(c_deg: Vec<f64>) -> Photometry {
        // One γ node; the value names its C so that the mirror can be read.
        let cd = c_deg.iter().map(|c| vec![*c, 2.0 * c]).collect();
        Photometry {
            gamma_deg: vec![0.0, 90.0],
            c_deg,
            cd,
        }
    }

    #[test]
    fn symmetric_c_ranges_fill_the_circle_by_their_mirror() {
        let q = table(vec![0.0, 45.0, 90.0]).full_circle().unwrap();
        assert_eq!(
            q.c_deg,
            [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0, 360.0]
        );
        let c_of: Vec<f64> = q.cd.iter().map(|r| r[0]).collect();
        // I(135) = I(45), I(225) = I(180 − 225 + 360 …) = I(45), I(270) = I(90).
        assert_eq!(c_of, [0.0, 45.0, 90.0, 45.0, 0.0, 45.0, 90.0, 45.0, 0.0]);
        let b = table(vec![0.0, 90.0, 180.0]).full_circle().unwrap();
        assert_eq!(b.c_deg, [0.0, 90.0, 180.0, 270.0, 360.0]);
        assert_eq!(
            b.cd.iter().map(|r| r[0]).collect::<Vec<_>>(),
            [0.0, 90.0, 180.0, 90.0, 0.0]
        );
        let r = table(vec![0.0]).full_circle().unwrap();
        assert_eq!(r.c_deg, [0.0, 360.0]);
        assert!(table(vec![0.0, 120.0]).full_circle().is_err());
        assert!(table(vec![90.0, 270.0]).full_circle().is_err());
    }
}

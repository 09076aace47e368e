//! The Zemax OpticStudio binary source file, the layout LED makers ship
//! beside TM-25 (its help file's "Binary Source File format"): a 208-byte
//! little-endian header of counts and total flux, then per ray
//! x y z l m n flux (f32), and the wavelength (µm) in the spectral form.
//!
//! | at | what |
//! |---|---|
//! | 0 | i32 identifier (1010), u32 number of rays, 100 bytes description |
//! | 108 | f32 source flux, f32 flux of this ray set, f32 wavelength µm (0: composite) |
//! | 120 | f32 inclination and azimuth ranges (4), u32 units: 0 m, 1 in, 2 cm, 3 ft, 4 mm |
//! | 140 | f32 location (3), rotation (3), scale (3), unused (4) |
//! | 192 | i32 ray format: 0 flux only, 2 spectral; i32 flux type: 0 W, 1 lm; 2 reserved |
//!
//! The header's location and rotation are not applied: the device places
//! the file (`position`, `direction`, `up`), as for every format.

use super::{FileRay, FileSpectrum, FluxUnit, RayFileData, RayFormat, checked_flux, checked_ray};

const HEADER: usize = 208;
pub const IDENTIFIER: i32 = 1010;

fn word(b: &[u8], at: usize) -> [u8; 4] {
    [b[at], b[at + 1], b[at + 2], b[at + 3]]
}

pub fn parse(bytes: &[u8]) -> Result<RayFileData, String> {
    if bytes.len() < HEADER {
        return Err(format!(
            "truncated: {} bytes, a Zemax source file's header alone is 208",
            bytes.len()
        ));
    }
    let i32_at = |at| i32::from_le_bytes(word(bytes, at));
    let f32_at = |at| f32::from_le_bytes(word(bytes, at));
    let id = i32_at(0);
    if id != IDENTIFIER {
        return Err(format!(
            "not a Zemax binary source file: identifier {id}, expected {IDENTIFIER}"
        ));
    }
    let n = u32::from_le_bytes(word(bytes, 4)) as u64;
    let source_flux = f32_at(108);
    let wavelength_um = f32_at(116);
    let units = u32::from_le_bytes(word(bytes, 136));
    let mm = match units {
        0 => 1000.0,
        1 => 25.4,
        2 => 10.0,
        3 => 304.8,
        4 => 1.0,
        u => {
            return Err(format!(
                "units {u} (byte 136) must be 0 (m), 1 (in), 2 (cm), 3 (ft) or 4 (mm)"
            ));
        }
    };
    let format = i32_at(192);
    let flux_type = i32_at(196);
    let spectral = match format {
        0 => false,
        2 => true,
        f => {
            return Err(format!(
                "ray format {f} (byte 192) must be 0 (flux only) or 2 (spectral)"
            ));
        }
    };
    let flux_unit = match (flux_type, spectral) {
        (0, _) => FluxUnit::W,
        (1, false) => FluxUnit::Lm,
        (1, true) => {
            return Err("flux type 1 (lumens) cannot go with the spectral ray format".into());
        }
        (t, _) => {
            return Err(format!(
                "flux type {t} (byte 196) must be 0 (watts) or 1 (lumens)"
            ));
        }
    };
    let record = if spectral { 32 } else { 28 };
    let rest = (bytes.len() - HEADER) as u64;
    if n == 0 || rest != n * record as u64 {
        return Err(format!(
            "the header promises {n} rays of {record} bytes after the 208-byte header, but {rest} bytes follow"
        ));
    }
    let mut rays = Vec::with_capacity(n as usize);
    for (i, r) in bytes[HEADER..].chunks_exact(record).enumerate() {
        let g = |k: usize| f32::from_le_bytes(word(r, 4 * k));
        let what = || format!("ray {} (byte {})", i + 1, HEADER + i * record);
        let p = [g(0), g(1), g(2)].map(|v| (v as f64 * mm) as f32);
        let (pos, dir) = checked_ray(p, [g(3), g(4), g(5)], &what)?;
        let flux = checked_flux(g(6), &what)?;
        let lambda_nm = if spectral {
            let um = g(7);
            if !(um.is_finite() && um > 0.0) {
                return Err(format!("{}: wavelength {um} µm must be > 0", what()));
            }
            Some(um * 1000.0)
        } else {
            None
        };
        rays.push(FileRay {
            pos,
            dir,
            flux,
            lambda_nm,
            table: None,
        });
    }
    let spectrum = if spectral {
        FileSpectrum::PerRay
    } else if wavelength_um.is_finite() && wavelength_um > 0.0 {
        FileSpectrum::Single(wavelength_um as f64 * 1000.0)
    } else {
        FileSpectrum::None
    };
    Ok(RayFileData {
        format: RayFormat::Zemax,
        rays,
        flux_unit,
        header_flux: (source_flux.is_finite() && source_flux > 0.0).then_some(source_flux as f64),
        spectrum,
        ignored: vec![],
    })
}

/// A Zemax binary source file (mm, watts; spectral when every ray has a
/// wavelength): for the tests.
pub fn write(rays: &[FileRay], description: &str) -> Vec<u8> {
    let spectral = rays.iter().all(|r| r.lambda_nm.is_some());
    let mut out = Vec::with_capacity(HEADER + rays.len() * 32);
    out.extend_from_slice(&IDENTIFIER.to_le_bytes());
    out.extend_from_slice(&(rays.len() as u32).to_le_bytes());
    let mut d = [0u8; 100];
    for (k, b) in description.bytes().take(99).enumerate() {
        d[k] = b;
    }
    out.extend_from_slice(&d);
    let total: f64 = rays.iter().map(|r| r.flux as f64).sum();
    for v in [total as f32, total as f32, 0.0, 0.0, 90.0, 0.0, 360.0] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&4u32.to_le_bytes());
    out.resize(192, 0);
    out.extend_from_slice(&(if spectral { 2i32 } else { 0 }).to_le_bytes());
    out.resize(HEADER, 0);
    for r in rays {
        for v in r.pos.iter().chain(&r.dir).chain([&r.flux]) {
            out.extend_from_slice(&v.to_le_bytes());
        }
        if spectral {
            out.extend_from_slice(&(r.lambda_nm.unwrap_or(0.0) / 1000.0).to_le_bytes());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rays(lambda: bool) -> Vec<FileRay> {
        (0..5)
            .map(|i| FileRay {
                pos: [i as f32, 0.5, -0.25],
                dir: [0.6, 0.0, 0.8],
                flux: 0.1 * (i + 1) as f32,
                lambda_nm: lambda.then_some(500.0 + 10.0 * i as f32),
                table: None,
            })
            .collect()
    }

    #[test]
    fn what_is_written_reads_back() {
        for lambda in [false, true] {
            let rs = rays(lambda);
            let back = parse(&write(&rs, "five rays")).unwrap();
            assert_eq!(back.rays.len(), 5);
            for (a, b) in rs.iter().zip(&back.rays) {
                assert_eq!(a.pos, b.pos);
                assert_eq!(a.flux, b.flux);
                match (a.lambda_nm, b.lambda_nm) {
                    (Some(x), Some(y)) => assert!((x - y).abs() < 1e-3),
                    (x, y) => assert_eq!(x, y),
                }
            }
            assert_eq!(back.spectrum == FileSpectrum::PerRay, lambda);
            assert!((back.header_flux.unwrap() - 1.5).abs() < 1e-6);
        }
    }

    #[test]
    fn metres_become_millimetres() {
        let mut b = write(&rays(false), "m");
        b[136..140].copy_from_slice(&0u32.to_le_bytes());
        let back = parse(&b).unwrap();
        assert_eq!(back.rays[2].pos, [2000.0, 500.0, -250.0]);
    }

    #[test]
    fn hostile_files_get_a_reason() {
        let good = write(&rays(false), "x");
        let mut wrong_id = good.clone();
        wrong_id[0..4].copy_from_slice(&7i32.to_le_bytes());
        let mut units = good.clone();
        units[136..140].copy_from_slice(&9u32.to_le_bytes());
        let mut zero_dir = good.clone();
        for k in 0..3 {
            zero_dir[208 + 12 + 4 * k..208 + 16 + 4 * k].copy_from_slice(&0f32.to_le_bytes());
        }
        for (bytes, want) in [
            (good[..100].to_vec(), "truncated"),
            (wrong_id, "identifier 7"),
            (units, "units 9"),
            (good[..good.len() - 1].to_vec(), "promises 5 rays"),
            (zero_dir, "ray 1"),
        ] {
            let e = parse(&bytes)
                .err()
                .unwrap_or_else(|| panic!("accepted ({want})"));
            assert!(e.contains(want), "{e:?} should say {want:?}");
        }
    }
}

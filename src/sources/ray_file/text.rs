//! Ray files as text: a CSV whose header line names the columns, in any
//! order — `x_mm, y_mm, z_mm, kx, ky, kz`, one of `flux_w` / `flux_lm`, and
//! optionally `wavelength_nm` — one ray per line; lines starting with `#`
//! are comments. The form a ray set exported from a spreadsheet or another
//! tracer's text output takes after renaming its columns.

use super::{FileRay, FileSpectrum, FluxUnit, RayFileData, RayFormat, checked_flux, checked_ray};

const GEOMETRY: [&str; 6] = ["x_mm", "y_mm", "z_mm", "kx", "ky", "kz"];

pub fn parse(bytes: &[u8]) -> Result<RayFileData, String> {
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(bytes);
    let header = reader
        .headers()
        .map_err(|e| format!("the header line: {e}"))?
        .clone();
    let find = |name: &str| header.iter().position(|h| h.eq_ignore_ascii_case(name));
    let mut geometry = [0usize; 6];
    for (k, name) in GEOMETRY.iter().enumerate() {
        geometry[k] = find(name).ok_or_else(|| {
            format!("the header line needs a column {name:?} (columns: x_mm, y_mm, z_mm, kx, ky, kz, flux_w or flux_lm, optional wavelength_nm)")
        })?;
    }
    let (flux_col, flux_unit) = match (find("flux_w"), find("flux_lm")) {
        (Some(c), None) => (c, FluxUnit::W),
        (None, Some(c)) => (c, FluxUnit::Lm),
        _ => return Err("the header line needs exactly one of the columns flux_w, flux_lm".into()),
    };
    let lambda_col = find("wavelength_nm");
    if let Some(unknown) = header.iter().find(|h| {
        !GEOMETRY
            .iter()
            .chain(&["flux_w", "flux_lm", "wavelength_nm"])
            .any(|k| h.eq_ignore_ascii_case(k))
    }) {
        return Err(format!("unknown column {unknown:?} in the header line"));
    }
    let mut rays = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| match e.position() {
            Some(p) => format!("line {}: {e}", p.line()),
            None => e.to_string(),
        })?;
        let line = rec.position().map_or(0, |p| p.line());
        let what = || format!("line {line}");
        let num = |c: usize| -> Result<f32, String> {
            let s = rec.get(c).unwrap_or("");
            s.parse::<f32>()
                .map_err(|_| format!("line {line}: {:?} is not a number ({})", s, &header[c]))
        };
        let mut g = [0f32; 6];
        for (k, &c) in geometry.iter().enumerate() {
            g[k] = num(c)?;
        }
        let (pos, dir) = checked_ray([g[0], g[1], g[2]], [g[3], g[4], g[5]], &what)?;
        let flux = checked_flux(num(flux_col)?, &what)?;
        let lambda_nm = match lambda_col {
            Some(c) => {
                let l = num(c)?;
                if !(l.is_finite() && l > 0.0) {
                    return Err(format!("line {line}: wavelength {l} nm must be > 0"));
                }
                Some(l)
            }
            None => None,
        };
        if lambda_nm.is_some() && flux_unit == FluxUnit::Lm {
            return Err("per-ray wavelengths need radiant flux (flux_w): lumens already weigh each wavelength by V(λ)".into());
        }
        rays.push(FileRay {
            pos,
            dir,
            flux,
            lambda_nm,
            table: None,
        });
    }
    Ok(RayFileData {
        format: RayFormat::Text,
        rays,
        flux_unit,
        header_flux: None,
        spectrum: if lambda_col.is_some() {
            FileSpectrum::PerRay
        } else {
            FileSpectrum::None
        },
        ignored: vec![],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_columns_in_any_order() {
        let t = "# two rays\nkz,ky,kx,z_mm,y_mm,x_mm,flux_w,wavelength_nm\n1,0,0,0,0,0,0.5,450\n0,0,2,0,1,0,0.25,550\n";
        let d = parse(t.as_bytes()).unwrap();
        assert_eq!(d.rays.len(), 2);
        assert_eq!(d.rays[1].dir, [1.0, 0.0, 0.0]);
        assert_eq!(d.rays[1].pos, [0.0, 1.0, 0.0]);
        assert_eq!(d.rays[1].lambda_nm, Some(550.0));
        assert_eq!(d.spectrum, FileSpectrum::PerRay);
    }

    #[test]
    fn errors_name_the_line() {
        for (t, want) in [
            (
                "x_mm,y_mm,z_mm,kx,ky,kz,flux_w\n0,0,0,0,0,1,1\n0,0,0,0,0,0,1\n",
                "line 3",
            ),
            (
                "x_mm,y_mm,z_mm,kx,ky,kz,flux_w\n0,0,0,0,0,1,abc\n",
                "line 2",
            ),
            ("x_mm,y_mm,z_mm,kx,ky,kz,flux_w\n0,0,0,0,0,1,-1\n", "line 2"),
            ("x_mm,y_mm,z_mm,kx,ky,kz\n", "flux_w, flux_lm"),
            ("x_mm,y_mm,z_mm,kx,ky,kz,flux_w,colour\n", "unknown column"),
            ("x_mm,y_mm,kx,ky,kz,flux_w\n", "\"z_mm\""),
            ("x_mm,y_mm,z_mm,kx,ky,kz,flux_w\n0,0,0,0,1\n", "line 2"),
        ] {
            let e = parse(t.as_bytes())
                .err()
                .unwrap_or_else(|| panic!("accepted {t:?}"));
            assert!(e.contains(want), "{e:?} should say {want:?}");
        }
    }
}

//! IES TM-25-13 ray files: a reader and a writer of our own (the standard's
//! text is not public; the layout below is its Table 4-2 as the public
//! reference implementations TM25RaySetTools and tm25ray document it, both
//! checked against vendor files; tests/ray_file.rs reads and writes against
//! tm25ray).
//!
//! Little-endian throughout. Offsets (bytes):
//!
//! | at | what (section) |
//! |---|---|
//! | 0 | "TM25" (4.7.1.1), i32 version 2013, i32 creation method |
//! | 12 | f32 total luminous flux lm, f32 total radiant flux W (NaN: unknown) |
//! | 20 | u64 number of rays (4.7.1.6) |
//! | 28 | 28 bytes date/time; 56 i32 start-position flag |
//! | 60 | i32 spectral identifier: 0 none, 1 one λ, 2 λ per ray, 3 one table, 4 a table index per ray |
//! | 64 | f32 the one λ (nm), f32 λ min, f32 λ max |
//! | 76 | i32 number of spectral tables, i32 additional items per ray, i32 bytes of additional text |
//! | 88 | reserved to 256 |
//! | 256 | 8 × i32 known-data flags: position, direction, radiant flux, λ, luminous flux, Stokes, tristimulus, spectrum index |
//! | 288 | 9 text fields of 1000 UTF-32 code points (name, manufacturer, …) |
//! | 36 288 | spectral tables: i32 N then N × (f32 λ, f32 value); the block padded to a multiple of 32 |
//! | then | one 512-byte UTF-32 name per additional item, then the additional text |
//! | then | the rays: x y z kx ky kz, then the flagged columns in flag order, then the additional items; all 4 bytes |
//!
//! Positions are mm. A file's record size must account for its length
//! exactly; with the Stokes flag, TM-25-20 adds a polarization-ellipse axis
//! (3 columns) after S1 S2 S3, and the length says which.

use super::{
    FileRay, FileSpectrum, FluxUnit, RayFileData, RayFormat, SpectralTable, checked_flux,
    checked_ray,
};

const TEXT_AT: usize = 288;
const TABLES_AT: usize = TEXT_AT + 9 * 1000 * 4;
/// The "unknown" NaN some writers store byte-swapped (7F 80 00 01 on disk):
/// read little-endian it is a denormal, not a NaN, and must not pass as a flux.
const SWAPPED_NAN_BITS: u32 = 0x0100_807F;

struct Cursor<'a> {
    bytes: &'a [u8],
}

impl Cursor<'_> {
    fn take<const N: usize>(&self, at: usize, what: &str) -> Result<[u8; N], String> {
        self.bytes
            .get(at..at + N)
            .and_then(|s| s.try_into().ok())
            .ok_or_else(|| {
                format!(
                    "truncated: {what} at byte {at} lies past the end ({} bytes)",
                    self.bytes.len()
                )
            })
    }
    fn i32(&self, at: usize, what: &str) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.take::<4>(at, what)?))
    }
    fn f32(&self, at: usize, what: &str) -> Result<f32, String> {
        Ok(f32::from_le_bytes(self.take::<4>(at, what)?))
    }
    fn u64(&self, at: usize, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take::<8>(at, what)?))
    }
}

/// A header float that may be marked unknown (any NaN, or the byte-swapped NaN).
fn known(v: f32) -> Option<f32> {
    if v.is_nan() || v.to_bits() == SWAPPED_NAN_BITS {
        None
    } else {
        Some(v)
    }
}

/// The known-data flags (4.7.2), in file order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Flags {
    pub radiant_flux: bool,
    pub wavelength: bool,
    pub luminous_flux: bool,
    pub stokes: bool,
    pub tristimulus: bool,
    pub spectrum_index: bool,
}

/// The header's fields a reader needs (TM-25-13 §4.7).
struct Header {
    lm: Option<f32>,
    w: Option<f32>,
    n_rays: u64,
    spectral_id: i32,
    single: f32,
    n_tables: i32,
    n_extra: i32,
    text_bytes: i32,
    flags: Flags,
}

fn header(c: &Cursor) -> Result<Header, String> {
    let version = c.i32(4, "the version")?;
    if version != 2013 {
        return Err(format!(
            "version {version}: only TM-25-13 files (version 2013) are read"
        ));
    }
    let lm = known(c.f32(12, "the luminous flux")?);
    let w = known(c.f32(16, "the radiant flux")?);
    for (v, what) in [(lm, "luminous"), (w, "radiant")] {
        if let Some(v) = v
            && !(v.is_finite() && v >= 0.0)
        {
            return Err(format!(
                "the header's total {what} flux {v} must be ≥ 0 or unknown (NaN)"
            ));
        }
    }
    let n_rays = c.u64(20, "the number of rays")?;
    let spectral_id = c.i32(60, "the spectral identifier")?;
    if !(0..=4).contains(&spectral_id) {
        return Err(format!(
            "spectral identifier {spectral_id} (byte 60) must be 0 to 4"
        ));
    }
    let single = c.f32(64, "the single wavelength")?;
    let n_tables = c.i32(76, "the number of spectral tables")?;
    let n_extra = c.i32(80, "the number of additional items")?;
    let text_bytes = c.i32(84, "the size of the additional text")?;
    if !(0..=65_535).contains(&n_tables) {
        return Err(format!(
            "number of spectral tables {n_tables} (byte 76) must lie in 0..65535"
        ));
    }
    if !(0..=1000).contains(&n_extra) {
        return Err(format!(
            "number of additional ray items {n_extra} (byte 80) must lie in 0..1000"
        ));
    }
    if text_bytes < 0 {
        return Err(format!(
            "size of the additional text {text_bytes} (byte 84) must be ≥ 0"
        ));
    }
    let mut f = [false; 8];
    for (k, flag) in f.iter_mut().enumerate() {
        let v = c.i32(256 + 4 * k, "the known-data flags")?;
        if v != 0 && v != 1 {
            return Err(format!(
                "known-data flag {} (byte {}) is {v}, must be 0 or 1",
                k + 1,
                256 + 4 * k
            ));
        }
        *flag = v == 1;
    }
    if !(f[0] && f[1]) {
        return Err("the position and direction flags (bytes 256, 260) must be 1".into());
    }
    let flags = Flags {
        radiant_flux: f[2],
        wavelength: f[3],
        luminous_flux: f[4],
        stokes: f[5],
        tristimulus: f[6],
        spectrum_index: f[7],
    };
    Ok(Header {
        lm,
        w,
        n_rays,
        spectral_id,
        single,
        n_tables,
        n_extra,
        text_bytes,
        flags,
    })
}

/// The spectral tables from byte 36 288, and where they end.
fn spectral_tables(c: &Cursor, n_tables: i32) -> Result<(Vec<SpectralTable>, usize), String> {
    let mut at = TABLES_AT;
    let mut tables: Vec<SpectralTable> = Vec::new();
    for k in 0..n_tables as usize {
        let n = c.i32(at, "a spectral table's size")?;
        if !(1..=1_000_000).contains(&n) {
            return Err(format!(
                "spectral table {} (byte {at}) has {n} points, must be 1..1000000",
                k + 1
            ));
        }
        at += 4;
        let (mut l, mut v) = (Vec::new(), Vec::new());
        for j in 0..n as usize {
            let (lj, vj) = (
                c.f32(at, "a spectral table")?,
                c.f32(at + 4, "a spectral table")?,
            );
            if !(lj.is_finite() && lj > 0.0 && vj.is_finite() && vj >= 0.0) {
                return Err(format!(
                    "spectral table {} point {}: wavelength {lj} must be > 0 and value {vj} ≥ 0",
                    k + 1,
                    j + 1
                ));
            }
            l.push(lj as f64);
            v.push(vj as f64);
            at += 8;
        }
        tables.push((l, v));
    }
    Ok((tables, at))
}

/// A record's spectrum index: an i32 (the standard), or an f32 (what one
/// reference writes), naming a table 1..n_tables; 0-based.
fn table_index(bits: u32, n_tables: i32) -> Option<u32> {
    let as_int = bits as i32;
    let as_float = f32::from_bits(bits);
    let idx = if (1..=n_tables).contains(&as_int) {
        as_int
    } else if as_float.fract() == 0.0 && (1.0..=n_tables as f32).contains(&as_float) {
        as_float as i32
    } else {
        return None;
    };
    Some((idx - 1) as u32)
}

/// Every ray record from byte `at`, checked.
fn read_rays(bytes: &[u8], at: usize, h: &Header, cols: &Columns) -> Result<Vec<FileRay>, String> {
    let (n_rays, spectral_id, n_tables) = (h.n_rays, h.spectral_id, h.n_tables);
    let record = 4 * (cols.total + h.n_extra as usize);
    let col_flux = cols.phi.or(cols.lm).ok_or("no flux column")?;
    let mut rays = Vec::with_capacity(n_rays as usize);
    for i in 0..n_rays as usize {
        let base = at + i * record;
        let r = &bytes[base..base + record];
        let g = |k: usize| f32::from_le_bytes([r[4 * k], r[4 * k + 1], r[4 * k + 2], r[4 * k + 3]]);
        let what = || format!("ray {} (byte {base})", i + 1);
        let (pos, dir) = checked_ray([g(0), g(1), g(2)], [g(3), g(4), g(5)], &what)?;
        let flux = checked_flux(g(col_flux), &what)?;
        let lambda_nm = match cols.lambda {
            Some(k) if spectral_id == 2 => {
                let l = g(k);
                if !(l.is_finite() && l > 0.0) {
                    return Err(format!("{}: wavelength {l} nm must be > 0", what()));
                }
                Some(l)
            }
            _ => None,
        };
        let table = match cols.index {
            Some(k) => {
                let bits = u32::from_le_bytes([r[4 * k], r[4 * k + 1], r[4 * k + 2], r[4 * k + 3]]);
                let Some(idx) = table_index(bits, n_tables) else {
                    return Err(format!(
                        "{}: spectrum index must name a table 1..{n_tables}",
                        what()
                    ));
                };
                Some(idx)
            }
            None => None,
        };
        rays.push(FileRay {
            pos,
            dir,
            flux,
            lambda_nm,
            table,
        });
    }
    Ok(rays)
}

/// What of the file a run does not use.
fn ignored_items(flags: &Flags, n_extra: i32) -> Vec<String> {
    let mut ignored = Vec::new();
    if flags.stokes {
        ignored.push("per-ray Stokes vectors (rays leave with the source's polarization)".into());
    }
    if flags.tristimulus {
        ignored.push("per-ray tristimulus X, Z (the colour comes from the spectrum)".into());
    }
    if n_extra > 0 {
        ignored.push(format!("{n_extra} additional items per ray"));
    }
    if flags.radiant_flux && flags.luminous_flux {
        ignored.push("the luminous-flux column (radiant flux is used)".into());
    }
    ignored
}

pub fn parse(bytes: &[u8]) -> Result<RayFileData, String> {
    let c = Cursor { bytes };
    if bytes.get(0..4) != Some(b"TM25") {
        return Err("not a TM-25 file: it does not start with \"TM25\"".into());
    }
    let h = header(&c)?;
    consistent(&h.flags, h.spectral_id, h.n_tables)?;
    let (mut tables, mut at) = spectral_tables(&c, h.n_tables)?;
    at += (32 - (at - TABLES_AT) % 32) % 32;
    at += 512 * h.n_extra as usize + h.text_bytes as usize;
    // The record: x y z kx ky kz, then the flagged columns in order, then
    // the additional items; the length decides whether an ellipse axis follows
    // the Stokes vector.
    let rest = (bytes.len() as u64).checked_sub(at as u64).ok_or_else(|| {
        format!(
            "truncated: the header ends at byte {at}, the file has {} bytes",
            bytes.len()
        )
    })?;
    let fits = |cols: &Columns| {
        h.n_rays > 0
            && h.n_rays
                .checked_mul(4 * (cols.total + h.n_extra as usize) as u64)
                == Some(rest)
    };
    let plain = Columns::new(&h.flags, 0);
    let cols = if fits(&plain) {
        plain
    } else if h.flags.stokes && fits(&Columns::new(&h.flags, 3)) {
        Columns::new(&h.flags, 3)
    } else {
        let record = 4 * (plain.total + h.n_extra as usize) as u64;
        return Err(format!(
            "the header promises {} rays of {record} bytes from byte {at}, but {rest} bytes follow",
            h.n_rays
        ));
    };
    let flux_unit = if h.flags.radiant_flux {
        FluxUnit::W
    } else {
        FluxUnit::Lm
    };
    let rays = read_rays(bytes, at, &h, &cols)?;
    let spectrum = match h.spectral_id {
        0 => FileSpectrum::None,
        1 => {
            if !(h.single.is_finite() && h.single > 0.0) {
                return Err(format!(
                    "spectral identifier 1 needs the wavelength at byte 64 > 0, got {}",
                    h.single
                ));
            }
            FileSpectrum::Single(h.single as f64)
        }
        2 => FileSpectrum::PerRay,
        3 => FileSpectrum::Shared(tables.swap_remove(0)),
        _ => FileSpectrum::Indexed(tables),
    };
    let ignored = ignored_items(&h.flags, h.n_extra);
    Ok(RayFileData {
        format: RayFormat::Tm25,
        rays,
        flux_unit,
        header_flux: match flux_unit {
            FluxUnit::W => h.w,
            FluxUnit::Lm => h.lm,
        }
        .filter(|v| *v > 0.0)
        .map(f64::from),
        spectrum,
        ignored,
    })
}

/// Where each column of a record sits (4-byte units).
struct Columns {
    phi: Option<usize>,
    lambda: Option<usize>,
    lm: Option<usize>,
    index: Option<usize>,
    /// The standard columns' count (the additional items follow).
    total: usize,
}

impl Columns {
    /// `ellipse`: 3 when a polarization-ellipse axis follows S1 S2 S3.
    fn new(f: &Flags, ellipse: usize) -> Columns {
        let mut next = 6;
        let mut col = |present: bool, width: usize| {
            present.then(|| {
                next += width;
                next - width
            })
        };
        let phi = col(f.radiant_flux, 1);
        let lambda = col(f.wavelength, 1);
        let lm = col(f.luminous_flux, 1);
        col(f.stokes, 3 + ellipse);
        col(f.tristimulus, 2);
        let index = col(f.spectrum_index, 1);
        Columns {
            phi,
            lambda,
            lm,
            index,
            total: next,
        }
    }
}

/// The standard's consistency rules between flags and spectral data.
fn consistent(f: &Flags, spectral_id: i32, n_tables: i32) -> Result<(), String> {
    if !(f.radiant_flux || f.luminous_flux) {
        return Err(
            "neither the radiant- nor the luminous-flux flag is set: the rays carry no flux".into(),
        );
    }
    if (spectral_id == 2 || spectral_id == 4) && !f.radiant_flux {
        return Err(format!(
            "spectral identifier {spectral_id} needs the radiant-flux flag"
        ));
    }
    if (spectral_id == 2) != f.wavelength {
        return Err(
            "the wavelength flag must be set exactly when the spectral identifier is 2".into(),
        );
    }
    if (spectral_id == 4) != f.spectrum_index {
        return Err(
            "the spectrum-index flag must be set exactly when the spectral identifier is 4".into(),
        );
    }
    if (spectral_id == 3 || spectral_id == 4) && n_tables < 1 {
        return Err(format!(
            "spectral identifier {spectral_id} needs at least one spectral table"
        ));
    }
    if f.tristimulus && !f.luminous_flux {
        return Err("the tristimulus flag needs the luminous-flux flag".into());
    }
    if f.stokes && !f.radiant_flux {
        return Err("the Stokes flag needs the radiant-flux flag".into());
    }
    Ok(())
}

/// A TM-25-13 file of radiant-flux rays (and a wavelength per ray, or one
/// shared spectral table): what the bundled example and the tests write.
pub fn write(rays: &[FileRay], spectrum: &FileSpectrum, name: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(TABLES_AT + 64 + rays.len() * 32);
    let i32le = |o: &mut Vec<u8>, v: i32| o.extend_from_slice(&v.to_le_bytes());
    let f32le = |o: &mut Vec<u8>, v: f32| o.extend_from_slice(&v.to_le_bytes());
    out.extend_from_slice(b"TM25");
    i32le(&mut out, 2013);
    i32le(&mut out, 0); // creation method: simulation
    let total: f64 = rays.iter().map(|r| r.flux as f64).sum();
    f32le(&mut out, f32::NAN); // luminous flux: unknown
    f32le(&mut out, total as f32);
    out.extend_from_slice(&(rays.len() as u64).to_le_bytes());
    out.extend_from_slice(&[0u8; 28]);
    i32le(&mut out, 0);
    let (id, single, tables): (i32, f32, Vec<&SpectralTable>) = match spectrum {
        FileSpectrum::None => (0, f32::NAN, vec![]),
        FileSpectrum::Single(l) => (1, *l as f32, vec![]),
        FileSpectrum::PerRay => (2, f32::NAN, vec![]),
        FileSpectrum::Shared(t) => (3, f32::NAN, vec![t]),
        FileSpectrum::Indexed(ts) => (4, f32::NAN, ts.iter().collect()),
    };
    i32le(&mut out, id);
    f32le(&mut out, single);
    let lambdas: Vec<f32> = match spectrum {
        FileSpectrum::PerRay => rays.iter().filter_map(|r| r.lambda_nm).collect(),
        _ => tables
            .iter()
            .flat_map(|t| t.0.iter().map(|&l| l as f32))
            .collect(),
    };
    f32le(&mut out, lambdas.iter().copied().fold(f32::NAN, f32::min));
    f32le(&mut out, lambdas.iter().copied().fold(f32::NAN, f32::max));
    i32le(&mut out, tables.len() as i32);
    i32le(&mut out, 0);
    i32le(&mut out, 0);
    out.resize(256, 0);
    let per_ray_lambda = id == 2;
    for flag in [
        true,
        true,
        true,
        per_ray_lambda,
        false,
        false,
        false,
        id == 4,
    ] {
        i32le(&mut out, flag as i32);
    }
    for (k, ch) in name.chars().take(999).enumerate() {
        let at = TEXT_AT + 4 * k;
        out.resize(at, 0);
        out.extend_from_slice(&(ch as u32).to_le_bytes());
    }
    out.resize(TABLES_AT, 0);
    for t in &tables {
        i32le(&mut out, t.0.len() as i32);
        for (l, v) in t.0.iter().zip(&t.1) {
            f32le(&mut out, *l as f32);
            f32le(&mut out, *v as f32);
        }
    }
    let pad = (32 - (out.len() - TABLES_AT) % 32) % 32;
    out.resize(out.len() + pad, 0);
    for r in rays {
        for v in r.pos.iter().chain(&r.dir) {
            f32le(&mut out, *v);
        }
        f32le(&mut out, r.flux);
        if per_ray_lambda {
            f32le(&mut out, r.lambda_nm.unwrap_or(f32::NAN));
        }
        if id == 4 {
            i32le(&mut out, r.table.unwrap_or(0) as i32 + 1);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rays(n: usize, lambda: bool) -> Vec<FileRay> {
        (0..n)
            .map(|i| {
                let a = i as f32 * 0.3;
                FileRay {
                    pos: [a.cos(), a.sin(), -0.1 * i as f32],
                    dir: [0.0, (a * 0.1).sin(), (a * 0.1).cos()],
                    flux: 1e-3 * (1 + i % 3) as f32,
                    lambda_nm: lambda.then_some(450.0 + i as f32),
                    table: None,
                }
            })
            .collect()
    }

    #[test]
    fn what_is_written_reads_back() {
        for spectrum in [
            FileSpectrum::None,
            FileSpectrum::Single(555.0),
            FileSpectrum::PerRay,
            FileSpectrum::Shared((vec![400.0, 500.0, 600.0], vec![0.5, 1.0, 0.25])),
        ] {
            let rs = rays(7, spectrum == FileSpectrum::PerRay);
            let bytes = write(&rs, &spectrum, "test LED");
            let back = parse(&bytes).unwrap();
            assert_eq!(back.rays.len(), 7);
            for (a, b) in rs.iter().zip(&back.rays) {
                assert_eq!(a.pos, b.pos);
                assert_eq!(a.flux, b.flux);
                assert_eq!(a.lambda_nm, b.lambda_nm);
                for k in 0..3 {
                    assert!((a.dir[k] - b.dir[k]).abs() < 1e-6);
                }
            }
            assert_eq!(back.spectrum, spectrum);
            assert_eq!(back.flux_unit, FluxUnit::W);
            let total: f64 = rs.iter().map(|r| r.flux as f64).sum();
            assert!((back.header_flux.unwrap() - total).abs() < 1e-6 * total);
        }
    }

    #[test]
    fn indexed_tables_read_back_one_based() {
        let mut rs = rays(4, false);
        for (i, r) in rs.iter_mut().enumerate() {
            r.table = Some((i % 2) as u32);
        }
        let s = FileSpectrum::Indexed(vec![
            (vec![440.0, 460.0], vec![1.0, 1.0]),
            (vec![540.0, 560.0, 580.0], vec![1.0, 2.0, 1.0]),
        ]);
        let back = parse(&write(&rs, &s, "two chips")).unwrap();
        assert_eq!(back.spectrum, s);
        let idx: Vec<_> = back.rays.iter().map(|r| r.table).collect();
        assert_eq!(idx, vec![Some(0), Some(1), Some(0), Some(1)]);
    }

    #[test]
    fn hostile_files_get_a_reason() {
        let good = write(&rays(3, false), &FileSpectrum::None, "x");
        let cases: Vec<(Vec<u8>, &str)> = vec![
            (b"TM2".to_vec(), "does not start"),
            (good[..1000].to_vec(), "truncated"),
            (
                {
                    let mut b = good.clone();
                    b[4..8].copy_from_slice(&2020i32.to_le_bytes());
                    b
                },
                "version 2020",
            ),
            (good[..good.len() - 4].to_vec(), "promises 3 rays"),
            (
                {
                    let mut b = good.clone();
                    b[264..268].copy_from_slice(&0i32.to_le_bytes()); // no radiant flux
                    b
                },
                "no flux",
            ),
            (
                {
                    let mut b = good.clone();
                    b[60..64].copy_from_slice(&2i32.to_le_bytes()); // λ per ray, no flag
                    b
                },
                "wavelength flag",
            ),
            (
                {
                    let mut b = good.clone();
                    let at = b.len() - 4; // last ray's flux
                    b[at..].copy_from_slice(&f32::NAN.to_le_bytes());
                    b
                },
                "ray 3",
            ),
            (
                {
                    let mut b = good.clone();
                    b[20..28].copy_from_slice(&u64::MAX.to_le_bytes());
                    b
                },
                "promises",
            ),
        ];
        for (bytes, want) in cases {
            let e = parse(&bytes)
                .err()
                .unwrap_or_else(|| panic!("accepted ({want})"));
            assert!(e.contains(want), "{e:?} should say {want:?}");
        }
    }

    #[test]
    fn additional_items_and_a_swapped_nan_are_understood() {
        let mut b = write(&rays(2, false), &FileSpectrum::None, "x");
        // The writer's luminous flux is a NaN; write the byte-swapped one.
        b[12..16].copy_from_slice(&[0x7F, 0x80, 0x00, 0x01]);
        b[16..20].copy_from_slice(&[0x7F, 0x80, 0x00, 0x01]);
        // One additional item: a 512-byte name before the rays, a column after.
        b[80..84].copy_from_slice(&1i32.to_le_bytes());
        let start = TABLES_AT;
        let mut out = b[..start].to_vec();
        out.extend_from_slice(&[0u8; 512]);
        for r in b[start..].chunks(28) {
            out.extend_from_slice(r);
            out.extend_from_slice(&7.0f32.to_le_bytes());
        }
        let back = parse(&out).unwrap();
        assert_eq!(back.rays.len(), 2);
        assert_eq!(
            back.header_flux, None,
            "a swapped NaN is unknown, not 2e-38 W"
        );
        assert_eq!(back.rays[1].flux, 2e-3);
        assert!(back.ignored.iter().any(|s| s.contains("additional")));
    }
}

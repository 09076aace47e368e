//! CIE 1931 2° colour-matching functions and the CIE 1924 photopic V(λ),
//! 360–830 nm at 1 nm (CVRL data, embedded), linearly interpolated.

use std::sync::OnceLock;

/// Maximum luminous efficacy of radiation, lm/W (CIE 015; V(555.016 nm) = 1).
pub const KM_LM_PER_W: f64 = 683.002;

const FIRST_NM: f64 = 360.0;

struct Tables {
    v: Vec<f64>,
    xyz: Vec<[f64; 3]>,
}

fn parse_rows(text: &str, cols: usize) -> Vec<Vec<f64>> {
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let row: Vec<f64> = l
                .split(',')
                .map(|c| {
                    c.trim()
                        .parse::<f64>()
                        .expect("embedded CIE table is valid")
                })
                .collect();
            assert_eq!(row.len(), cols, "embedded CIE table row width");
            row
        })
        .collect()
}

fn tables() -> &'static Tables {
    static T: OnceLock<Tables> = OnceLock::new();
    T.get_or_init(|| {
        let v = parse_rows(include_str!("data/photopic_v.csv"), 2)
            .into_iter()
            .map(|r| r[1])
            .collect();
        let xyz = parse_rows(include_str!("data/cie1931_2deg.csv"), 4)
            .into_iter()
            .map(|r| [r[1], r[2], r[3]])
            .collect();
        Tables { v, xyz }
    })
}

/// Linear interpolation into a 1 nm table starting at 360 nm; zero outside.
#[inline]
fn lerp_table<T: Copy>(table: &[T], lambda_nm: f64, mix: impl Fn(T, T, f64) -> T, zero: T) -> T {
    let x = lambda_nm - FIRST_NM;
    if !(x >= 0.0) {
        return zero;
    }
    let i = x.floor() as usize;
    if i + 1 >= table.len() {
        return if i + 1 == table.len() && x == i as f64 {
            table[i]
        } else {
            zero
        };
    }
    mix(table[i], table[i + 1], x - i as f64)
}

/// CIE 1924 photopic luminous efficiency V(λ).
#[inline]
pub fn photopic_v(lambda_nm: f64) -> f64 {
    lerp_table(&tables().v, lambda_nm, |a, b, f| a + (b - a) * f, 0.0)
}

/// CIE 1931 2° colour-matching functions (x̄, ȳ, z̄) at λ.
pub fn xyz_bar(lambda_nm: f64) -> [f64; 3] {
    lerp_table(
        &tables().xyz,
        lambda_nm,
        |a, b, f| {
            [
                a[0] + (b[0] - a[0]) * f,
                a[1] + (b[1] - a[1]) * f,
                a[2] + (b[2] - a[2]) * f,
            ]
        },
        [0.0; 3],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn v_peaks_at_555nm_and_matches_ybar() {
        assert!((photopic_v(555.0) - 1.0).abs() < 1e-6);
        for l in [400.0, 500.5, 600.25, 700.0] {
            assert!((photopic_v(l) - xyz_bar(l)[1]).abs() < 1e-9);
        }
        assert_eq!(photopic_v(300.0), 0.0);
        assert_eq!(photopic_v(900.0), 0.0);
        assert!(photopic_v(830.0) > 0.0);
    }
}

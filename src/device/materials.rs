//! Built-in materials, from published dispersion formulas (λ in µm):
//! - `vacuum`: n = 1.
//! - `air`: Ciddor (1996), standard dry air, 15 °C, 101 325 Pa.
//! - `pmma`, `pc`, `polystyrene`: one-term Sellmeier fits of Sultanova,
//!   Kasarova & Nikolov (2009), Acta Physica Polonica A 116, 585:
//!   PMMA n² − 1 = 1.1819 λ²/(λ² − 0.011313); PC 1.4182 λ²/(λ² − 0.021304);
//!   PS 1.4435 λ²/(λ² − 0.020216).
//! - `n-bk7`: Schott N-BK7 three-term Sellmeier (Schott datasheet).

use crate::optics::IndexModel;

pub const BUILTIN_NAMES: [&str; 6] = ["vacuum", "air", "pmma", "pc", "polystyrene", "n-bk7"];

pub fn builtin(name: &str) -> Option<IndexModel> {
    let one = |b: f64, c: f64| IndexModel::Sellmeier {
        b: vec![b],
        c: vec![c],
    };
    Some(match name {
        "vacuum" => IndexModel::Constant(1.0),
        "air" => IndexModel::Air,
        "pmma" => one(1.1819, 0.011313),
        "pc" => one(1.4182, 0.021304),
        "polystyrene" => one(1.4435, 0.020216),
        "n-bk7" => IndexModel::Sellmeier {
            b: vec![1.03961212, 0.231792344, 1.01046945],
            c: vec![0.00600069867, 0.0200179144, 103.560653],
        },
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_indices_at_the_sodium_d_line() {
        // n_d at 587.6 nm: N-BK7 1.5168 (Schott), PMMA ≈ 1.4905, PC ≈ 1.5849,
        // PS ≈ 1.5917 (Sultanova 2009), air 1.000277.
        for (name, nd, tol) in [
            ("n-bk7", 1.5168, 1e-4),
            ("pmma", 1.4905, 1e-3),
            ("pc", 1.5849, 1e-3),
            ("polystyrene", 1.5917, 1e-3),
            ("air", 1.000277, 3e-6),
            ("vacuum", 1.0, 0.0),
        ] {
            let n = builtin(name).unwrap().n(587.56);
            assert!((n - nd).abs() <= tol, "{name}: {n}");
        }
        // Normal dispersion: n falls with wavelength.
        let p = builtin("pmma").unwrap();
        assert!(p.n(450.0) > p.n(650.0));
    }
}

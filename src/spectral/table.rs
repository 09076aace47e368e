//! A quantity tabulated over wavelength: piecewise linear between its
//! points (λ nm strictly increasing, checked where the table is read), held
//! at the end values outside them.

/// The value at λ (nm) of the table `points` (λ, value).
pub fn interpolate(points: &[(f64, f64)], lambda_nm: f64) -> f64 {
    let i = points.partition_point(|&(l, _)| l <= lambda_nm);
    if i == 0 {
        return points[0].1;
    }
    if i == points.len() {
        return points[points.len() - 1].1;
    }
    let (l0, v0) = points[i - 1];
    let (l1, v1) = points[i];
    v0 + (v1 - v0) * (lambda_nm - l0) / (l1 - l0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_between_points_and_held_outside() {
        let t = [(400.0, 1.0), (500.0, 3.0), (700.0, 2.0)];
        assert_eq!(interpolate(&t, 300.0), 1.0);
        assert_eq!(interpolate(&t, 450.0), 2.0);
        assert_eq!(interpolate(&t, 600.0), 2.5);
        assert_eq!(interpolate(&t, 900.0), 2.0);
    }
}

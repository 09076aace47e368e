//! A prism film over a Lambertian source (no recycling: an absorbing floor
//! under mirror walls) against an independent calculation of its on-axis
//! gain: radiance is traced backward from the viewer through an explicit
//! polyline of three prisms and the flat bottom under them (a path leaving
//! that window sideways re-enters it a period over), branching deterministically at
//! every interface with the Fresnel reflectance (Rs + Rp)/2 — the scalar
//! model the run uses with polarization off — a path that ends going down
//! out of the film seeing the source's radiance L0 = Φ/(πA), one that ends
//! going up seeing nothing. Averaged over the position across a period and
//! over the directions of the far field's cap bin (θ ≤ 3°, cos-weighted).
//! Also: a transparent sheet's gain is 1, and the film's geometry mistakes
//! are named by their path.

mod common;

use common::*;
use glam::DVec3;
use lightguide::results::viewing::viewing_angle;
use lightguide::tally::Unit;

const PITCH: f64 = 0.05;
const APEX_DEG: f64 = 90.0;
const SUBSTRATE: f64 = 0.125;
const THETA_STEP_DEG: f64 = 6.0;

fn device(film: &str, rays: u64) -> String {
    format!(
        r#"{{ "name": "bef", "ambient": "vacuum",
  "bodies": [ {{ "name": "cavity", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [20, 20, 2] }}, "material": "vacuum",
      "faces": {{ "-z": {{ "type": "absorber" }},
                 "+x": {{ "type": "mirror", "reflectance": 1 }}, "-x": {{ "type": "mirror", "reflectance": 1 }},
                 "+y": {{ "type": "mirror", "reflectance": 1 }}, "-y": {{ "type": "mirror", "reflectance": 1 }} }},
      "films": {{ "+z": [ {film} ] }} }} ],
  "sources": [ {{ "type": "led", "name": "led", "position": [0, 0, -0.99], "direction": [0, 0, 1], "up": [0, 1, 0], "size": [2, 2],
       "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
  "observers": [ {{ "type": "far_field", "name": "ff", "face": "cavity.+z", "theta_step_deg": {THETA_STEP_DEG}, "phi_step_deg": 30 }} ],
  "emitting_face": "cavity.+z",
  "simulation": {{ "rays": {rays}, "batches": 40, "seed": 8, "polarization": "off" }} }}"#
    )
}

/// The face-averaged luminance along the normal over L0 = Φ/(πA), ± SE.
fn measured_gain(film: &str, rays: u64) -> (f64, f64) {
    let run = run_json(&device(film, rays), 0);
    let r = &run.result;
    let v = viewing_angle(&run.device, r, 0).expect("a face far field");
    let j = v
        .horizontal
        .theta_deg
        .iter()
        .position(|t| *t == 0.0)
        .unwrap();
    let l = v.horizontal.luminance_cd_m2[j];
    let phi_lm = r.stats.get(r.layout.emitted(Unit::Lm)).mean;
    let l0 = phi_lm / (std::f64::consts::PI * 400e-6);
    (l.mean / l0, l.std_err / l0)
}

/// Unpolarized Fresnel reflectance (Rs + Rp)/2 (Hecht eq. 4.42–4.43); 1 past the critical angle.
fn reflectance(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let sin_t = n1 / n2 * (1.0 - cos_i * cos_i).max(0.0).sqrt();
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// The film's boundary in the cross-section (y across the grooves, z up):
/// faces of prisms −1, 0, 1 and the flat bottom under them, each with its
/// outward normal (out of the film). A rounded apex of radius ρ is the
/// circle touching both faces (centre on the axis at distance ρ from each),
/// drawn here as 200 chords of its arc between the tangent points, each
/// with the arc's normal at the chord's middle — the run traces the circle
/// itself (transport/prism.rs).
type Seg = ([f64; 2], [f64; 2], [f64; 2]);

struct Boundary {
    segs: Vec<Seg>,
    /// Each rounded apex's chords, with the circle they lie on (centre,
    /// radius): a ray whose line misses the circle skips them.
    arcs: Vec<([f64; 2], f64, Vec<Seg>)>,
    h: f64,
}

impl Boundary {
    fn new(rho: f64) -> Boundary {
        let half = (APEX_DEG / 2.0).to_radians();
        let h_sharp = 0.5 * PITCH / half.tan();
        let mut segs = Vec::new();
        let mut arcs = Vec::new();
        let mut top = h_sharp;
        for j in -1..=1 {
            let x0 = j as f64 * PITCH;
            let n_left = [-half.cos(), half.sin()];
            let n_right = [half.cos(), half.sin()];
            if rho == 0.0 {
                let apex = [x0 + 0.5 * PITCH, h_sharp];
                segs.push(([x0, 0.0], apex, n_left));
                segs.push((apex, [x0 + PITCH, 0.0], n_right));
                continue;
            }
            // The centre: on the axis, at distance ρ from both faces.
            let c = [x0 + 0.5 * PITCH, h_sharp - rho / half.sin()];
            let t_left = [c[0] + rho * n_left[0], c[1] + rho * n_left[1]];
            let t_right = [c[0] + rho * n_right[0], c[1] + rho * n_right[1]];
            segs.push(([x0, 0.0], t_left, n_left));
            segs.push((t_right, [x0 + PITCH, 0.0], n_right));
            // The arc from the left tangent point over the top to the right one.
            let (a0, a1) = (n_left[1].atan2(n_left[0]), n_right[1].atan2(n_right[0]));
            let k = 200;
            let at = |i: usize| a0 + (a1 - a0) * i as f64 / k as f64;
            let mut chords = Vec::new();
            for i in 0..k {
                let (u, v) = (at(i), at(i + 1));
                let m = 0.5 * (u + v);
                chords.push((
                    [c[0] + rho * u.cos(), c[1] + rho * u.sin()],
                    [c[0] + rho * v.cos(), c[1] + rho * v.sin()],
                    [m.cos(), m.sin()],
                ));
            }
            arcs.push((c, rho, chords));
            top = c[1] + rho;
        }
        segs.push(([-PITCH, -SUBSTRATE], [2.0 * PITCH, -SUBSTRATE], [0.0, -1.0]));
        Boundary { segs, arcs, h: top }
    }

    /// The nearest crossing of the ray (o, d) (cross-section components).
    fn hit(&self, o: [f64; 2], d: [f64; 2]) -> Option<(f64, [f64; 2])> {
        let mut best: Option<(f64, [f64; 2])> = None;
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let near = |c: &[f64; 2], r: f64| {
            // The line's distance from the centre, with a margin for the chords.
            let w = [c[0] - o[0], c[1] - o[1]];
            (w[0] * d[1] - w[1] * d[0]).abs() / len <= 1.01 * r
        };
        let chords = self
            .arcs
            .iter()
            .filter(|(c, r, _)| len > 1e-15 && near(c, *r))
            .flat_map(|(_, _, segs)| segs);
        for (a, b, n) in self.segs.iter().chain(chords) {
            let e = [b[0] - a[0], b[1] - a[1]];
            let den = d[0] * e[1] - d[1] * e[0];
            if den.abs() < 1e-15 {
                continue;
            }
            let w = [a[0] - o[0], a[1] - o[1]];
            let t = (w[0] * e[1] - w[1] * e[0]) / den;
            let s = (w[0] * d[1] - w[1] * d[0]) / den;
            if t > 1e-10 && (-1e-12..=1.0 + 1e-12).contains(&s) && best.is_none_or(|(bt, _)| t < bt)
            {
                best = Some((t, *n));
            }
        }
        best
    }
}

/// Radiance (over L0) arriving at (y, z) from direction −d, the ray going
/// along d, in the film or outside it.
fn radiance(b: &Boundary, o: [f64; 2], d: DVec3, inside: bool, w: f64, n: f64, depth: u32) -> f64 {
    if w < 1e-9 || depth > 400 {
        return 0.0;
    }
    let mut o = [o[0].rem_euclid(PITCH), o[1]];
    let (t, nn) = loop {
        if let Some(h) = b.hit(o, [d.y, d.z]) {
            break h;
        }
        if !inside && d.z >= 0.0 && o[1] >= b.h - 1e-12 {
            return 0.0; // above the prisms, going up: the dark surroundings
        }
        if !inside && d.z < 0.0 && o[1] <= -SUBSTRATE + 1e-12 {
            return 1.0; // below the film: the source
        }
        // Out of the window sideways: on into the next period.
        let t = if d.y > 0.0 {
            (2.0 * PITCH - o[0]) / d.y
        } else {
            (-PITCH - o[0]) / d.y
        };
        o = [(o[0] + t * d.y).rem_euclid(PITCH), o[1] + t * d.z];
    };
    let p = [o[0] + t * d.y, o[1] + t * d.z];
    let normal = DVec3::new(0.0, nn[0], nn[1]);
    let facing = if d.dot(normal) < 0.0 { normal } else { -normal };
    let cos_i = -d.dot(facing);
    let (n1, n2) = if inside { (n, 1.0) } else { (1.0, n) };
    let r = reflectance(cos_i, n1, n2);
    let d_r = d + 2.0 * cos_i * facing;
    let mut sum = r * radiance(b, p, d_r, inside, w * r, n, depth + 1);
    if r < 1.0 {
        let eta = n1 / n2;
        let cos_t = (1.0 - eta * eta * (1.0 - cos_i * cos_i)).sqrt();
        let d_t = (eta * d + (eta * cos_i - cos_t) * facing).normalize();
        sum += (1.0 - r) * radiance(b, p, d_t, !inside, w * (1.0 - r), n, depth + 1);
    }
    sum
}

/// The gain averaged over the cap θ ≤ Δθ/2 (cos-weighted: sin²θ uniform)
/// and over the position across the period.
fn computed_gain(n: f64, rho: f64) -> f64 {
    let b = Boundary::new(rho);
    let h = b.h;
    let s2max = (0.5 * THETA_STEP_DEG).to_radians().sin().powi(2);
    let (n_theta, n_phi, n_x) = (4, 8, 200);
    let mut sum = 0.0;
    for i in 0..n_theta {
        let sin_t = (s2max * (i as f64 + 0.5) / n_theta as f64).sqrt();
        let cos_t = (1.0 - sin_t * sin_t).sqrt();
        for k in 0..n_phi {
            let phi = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / n_phi as f64;
            let view = DVec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t);
            for m in 0..n_x {
                let y = PITCH * (m as f64 + 0.5) / n_x as f64;
                sum += radiance(&b, [y, h + 1e-9], -view, false, 1.0, n, 0);
            }
        }
    }
    sum / (n_theta * n_phi * n_x) as f64
}

#[test]
fn a_prism_films_on_axis_gain_matches_a_backward_calculation() {
    let n = lightguide::device::materials::builtin("pc")
        .unwrap()
        .n(550.0);
    let want = computed_gain(n, 0.0);
    let film = format!(
        r#"{{ "type": "prism", "apex_deg": {APEX_DEG}, "pitch_um": {}, "groove_deg": 0, "substrate_mm": {SUBSTRATE} }}"#,
        PITCH * 1000.0
    );
    let (g, se) = measured_gain(&film, env_u64("PRISM_RAYS", 16_000_000));
    assert!(
        (g - want).abs() <= 4.0 * se + 0.002,
        "on-axis gain {g} ± {se} against {want} computed (n = {n})"
    );
    // The same film turned 90° in its plane sees the same on-axis gain.
    let turned = film.replace(r#""groove_deg": 0"#, r#""groove_deg": 90"#);
    let (g2, se2) = measured_gain(&turned, env_u64("PRISM_RAYS", 16_000_000) / 4);
    assert!(
        (g2 - want).abs() <= 4.0 * se2 + 0.002,
        "turned: {g2} ± {se2} against {want}"
    );
}

#[test]
fn a_rounded_apex_lowers_the_gain_as_the_backward_calculation_says() {
    let n = lightguide::device::materials::builtin("pc")
        .unwrap()
        .n(550.0);
    let rho = 0.02; // 20 µm on 50 µm prisms (at most 35 µm)
    let want = computed_gain(n, rho);
    let sharp = computed_gain(n, 0.0);
    let film = format!(
        r#"{{ "type": "prism", "apex_deg": {APEX_DEG}, "pitch_um": {}, "groove_deg": 0, "substrate_mm": {SUBSTRATE}, "apex_radius_um": {} }}"#,
        PITCH * 1000.0,
        rho * 1000.0
    );
    let (g, se) = measured_gain(&film, env_u64("PRISM_RAYS", 16_000_000) / 2);
    eprintln!("rounded {rho} mm: {g} ± {se} against {want} computed (sharp {sharp})");
    // The rounding matters at this size (the test can tell it from sharp).
    assert!((sharp - want).abs() > 0.02, "sharp {sharp}, rounded {want}");
    assert!(
        (g - want).abs() <= 4.0 * se + 0.002,
        "on-axis gain {g} ± {se} against {want} computed"
    );
}

#[test]
fn a_transparent_sheet_has_unit_gain() {
    let (g, se) = measured_gain(
        r#"{ "type": "absorbing_polarizer", "axis_deg": 0, "t_pass": 1, "t_block": 1 }"#,
        1_000_000,
    );
    assert!((g - 1.0).abs() <= 4.0 * se + 1e-3, "{g} ± {se}");
}

#[test]
fn prism_mistakes_are_named_by_their_path() {
    for (film, path) in [
        (
            r#"{ "type": "prism", "apex_deg": 5, "pitch_um": 50, "groove_deg": 0 }"#,
            "apex_deg",
        ),
        (
            r#"{ "type": "prism", "apex_deg": 90, "pitch_um": 0, "groove_deg": 0 }"#,
            "pitch_um",
        ),
        (
            r#"{ "type": "prism", "apex_deg": 90, "pitch_um": 50, "groove_deg": 0, "substrate_mm": -1 }"#,
            "substrate_mm",
        ),
        (
            r#"{ "type": "prism", "apex_deg": 90, "pitch_um": 50 }"#,
            "groove_deg",
        ),
        (
            r#"{ "type": "prism", "apex_deg": 90, "pitch_um": 50, "groove_deg": 0, "apex_radius_um": 40 }"#,
            "apex_radius_um",
        ),
        (
            r#"{ "type": "prism", "apex_deg": 90, "pitch_um": 50, "groove_deg": 0, "apex_radius_um": -1 }"#,
            "apex_radius_um",
        ),
    ] {
        let e = lightguide::device::Device::from_json(
            &device(film, 1000),
            "t.json",
            std::path::Path::new("."),
        )
        .expect_err(path)
        .to_string();
        assert!(
            e.contains("bodies[0].films.+z") && e.contains(path),
            "{path}: {e}"
        );
    }
}

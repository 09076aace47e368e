//! Measured sources from ray files: our TM-25 reader and writer against an
//! independent implementation (tm25ray, both directions); a ray file of a
//! cosine source gives the cosine law in the far field; the same rays as
//! TM-25, Zemax binary and text give the same run bit for bit; a ray's
//! wavelength stays tied to its direction; bad files are refused naming the
//! field and the file.

mod common;

use std::path::Path;

use common::{cosine_share, lg, run_json_in};
use lightguide::sampling::Rng;
use lightguide::sources::ray_file::{
    self, FileRay, FileSpectrum, FluxUnit, RayFormat, tm25, zemax,
};
use lightguide::spectral::{KM_LM_PER_W, photopic_v};
use lightguide::tally::Unit;

/// `n` rays from a 1 × 0.5 mm square at z = 0 with cosine-distributed
/// directions about +z; fluxes vary (1 : 2 : 3) so the alias table is used.
fn cosine_rays(n: usize, seed: u64, lambda: bool) -> Vec<FileRay> {
    let mut rng = Rng::stream(seed, 9, 9);
    (0..n)
        .map(|i| {
            let cos_t = rng.uniform_open0().sqrt();
            let sin_t = (1.0 - cos_t * cos_t).sqrt();
            let phi = 2.0 * std::f64::consts::PI * rng.uniform();
            FileRay {
                pos: [
                    (rng.uniform() - 0.5) as f32,
                    (0.5 * (rng.uniform() - 0.5)) as f32,
                    0.0,
                ],
                dir: [
                    (sin_t * phi.cos()) as f32,
                    (sin_t * phi.sin()) as f32,
                    cos_t as f32,
                ],
                flux: 1e-5 * (1 + i % 3) as f32,
                lambda_nm: lambda.then(|| (420.0 + 300.0 * rng.uniform()) as f32),
                table: None,
            }
        })
        .collect()
}

fn device(file: &str, extra: &str, rays: u64) -> String {
    format!(
        r#"{{
      "name": "ray-file", "ambient": "vacuum",
      "bodies": [ {{ "name": "dot", "shape": {{ "type": "box", "center": [0, 0, -1000], "size": [0.001, 0.001, 0.001] }}, "finish": {{ "type": "absorber" }} }} ],
      "sources": [ {{ "type": "ray_file", "name": "led", "file": "{file}", "position": [0, 0, 0], "direction": [0, 0, 1]{extra} }} ],
      "observers": [ {{ "type": "far_field", "name": "ff", "axis": [0, 0, 1], "theta_step_deg": 10, "phi_step_deg": 30 }} ],
      "simulation": {{ "rays": {rays}, "batches": 20, "seed": 5 }}
    }}"#
    )
}

#[test]
fn tm25ray_reads_what_we_write_and_we_read_what_it_writes() {
    use tm25ray::{Header, KnownDataFlags, Ray, SpectralId, Tm25File, write_tm25};
    let ours = cosine_rays(500, 1, true);
    // Ours → tm25ray.
    let bytes = tm25::write(&ours, &FileSpectrum::PerRay, "cosine");
    let f = Tm25File::parse(&bytes).expect("tm25ray reads our file");
    assert_eq!(f.header.n_rays, 500);
    assert_eq!(f.header.spectral_id, SpectralId::PerRayWavelength);
    for (a, b) in ours.iter().zip(f.rays.iter()) {
        assert_eq!([b.x, b.y, b.z], a.pos);
        assert_eq!(b.radiant_flux_w, Some(a.flux));
        assert_eq!(b.wavelength_nm, a.lambda_nm);
        for k in 0..3 {
            assert!((b.direction()[k] - a.dir[k]).abs() < 1e-6);
        }
    }
    let total: f32 = ours.iter().map(|r| r.flux).sum();
    assert!(
        (f.header.radiant_flux_w - total).abs() < 1e-5 * total,
        "{} vs {total}",
        f.header.radiant_flux_w
    );
    // tm25ray → ours: a radiometric file with a wavelength per ray, and a
    // photometric one with one shared spectral table.
    let mut h = Header::new(KnownDataFlags {
        wavelength: true,
        ..KnownDataFlags::radiometric()
    });
    h.spectral_id = SpectralId::PerRayWavelength;
    h.radiant_flux_w = total;
    let theirs: Vec<Ray> = ours
        .iter()
        .map(|r| {
            Ray::new(r.pos, r.dir)
                .with_radiant_flux(r.flux)
                .with_wavelength(r.lambda_nm.unwrap())
        })
        .collect();
    let mut out = Vec::new();
    write_tm25(&mut out, &h, &theirs).unwrap();
    let back = ray_file::parse(&out, RayFormat::Tm25).expect("we read tm25ray's file");
    assert_eq!(back.rays.len(), 500);
    assert_eq!(back.spectrum, FileSpectrum::PerRay);
    assert_eq!(back.flux_unit, FluxUnit::W);
    for (a, b) in ours.iter().zip(&back.rays) {
        assert_eq!((a.pos, a.flux, a.lambda_nm), (b.pos, b.flux, b.lambda_nm));
    }
    let mut h = Header::new(KnownDataFlags::photometric());
    h.spectral_id = SpectralId::SharedTable;
    h.luminous_flux_lm = 12.5;
    h.spectra = vec![tm25ray::SpectralTable {
        wavelengths_nm: vec![400.0, 500.0, 600.0, 700.0],
        values: vec![10.0, 100.0, 60.0, 5.0],
    }];
    let theirs: Vec<Ray> = ours
        .iter()
        .map(|r| Ray::new(r.pos, r.dir).with_luminous_flux(0.025))
        .collect();
    let mut out = Vec::new();
    write_tm25(&mut out, &h, &theirs).unwrap();
    let back = ray_file::parse(&out, RayFormat::Tm25).expect("we read tm25ray's photometric file");
    assert_eq!(back.flux_unit, FluxUnit::Lm);
    assert_eq!(back.header_flux, Some(12.5));
    assert_eq!(
        back.spectrum,
        FileSpectrum::Shared((
            vec![400.0, 500.0, 600.0, 700.0],
            vec![10.0, 100.0, 60.0, 5.0]
        ))
    );
    assert!(back.rays.iter().all(|r| r.flux == 0.025));
}

#[test]
fn a_ray_file_of_a_cosine_source_gives_the_cosine_law() {
    let dir = tempfile::tempdir().unwrap();
    let n_file = 60_000;
    let rays = cosine_rays(n_file, 2, false);
    std::fs::write(
        dir.path().join("cos.tm25ray"),
        tm25::write(&rays, &FileSpectrum::None, "cosine"),
    )
    .unwrap();
    let json = device(
        "cos.tm25ray",
        r#", "spectrum": { "type": "monochromatic", "wavelength_nm": 555 }, "flux": { "w": 1 }"#,
        1_000_000,
    )
    .replace(r#""batches": 20"#, r#""batches": 100"#);
    let run = run_json_in(&json, dir.path(), Default::default());
    let bins = &run.result.far_fields[0];
    // The file's own share of flux in each bin.
    let total: f64 = rays.iter().map(|r| r.flux as f64).sum();
    let mut share = vec![0.0; bins.len()];
    for r in &rays {
        let d = glam::DVec3::new(r.dir[0] as f64, r.dir[1] as f64, r.dir[2] as f64).normalize();
        // A pole cap's flux is shared by its ring's φ bins.
        let ring = bins.bins_of_direction(bins.bin(d));
        let k = ring.len() as f64;
        for b in ring {
            share[b] += r.flux as f64 / total / k;
        }
    }
    // Per ray of the file, flux shares vary 1:2:3: the variance of a bin's
    // share is Σ fᵢ²·p(1−p)/… ≈ p(1−p)·(Σf²)/(Σf)².
    let eff_n = total * total / rays.iter().map(|r| (r.flux as f64).powi(2)).sum::<f64>();
    // Per bin z against (a) the file itself — the sampler's draws are the
    // only noise — and (b) the cosine law, within the run's and the file's
    // own noise. ~130 bins of 100 batches: |z| ≤ 5 each, χ²/dof near 1 (a cap
    // counted once: its ring's bins hold the same value).
    let (mut chi_a, mut chi_b, mut n) = (0.0, 0.0, 0);
    for b in 0..bins.len() {
        let sim = run
            .result
            .stats
            .get(run.result.layout.far_field(0, Unit::W, b));
        let j = b / bins.n_phi;
        let p = cosine_share(bins, b, 10.0);
        if p == 0.0 {
            assert_eq!(sim.mean, 0.0, "bin {b}: light beyond 90°");
            continue;
        }
        let za = (sim.mean - share[b]) / sim.std_err;
        let se_b = (sim.std_err.powi(2) + p * (1.0 - p) / eff_n).sqrt();
        let zb = (sim.mean - p) / se_b;
        assert!(
            za.abs() <= 5.0 && zb.abs() <= 5.0,
            "bin {b} (θ, φ {:?}): {} ± {} against the file's {} (z {za:.2}) and the cosine law's {p} (z {zb:.2})",
            bins.centre_deg(b),
            sim.mean,
            sim.std_err,
            share[b]
        );
        if j > 0 || b % bins.n_phi == 0 {
            chi_a += za * za;
            chi_b += zb * zb;
            n += 1;
        }
    }
    let (chi_a, chi_b) = (chi_a / n as f64, chi_b / n as f64);
    let band = 4.0 * (2.0 / n as f64).sqrt();
    eprintln!("χ²/dof {chi_a:.3} (file), {chi_b:.3} (cosine law) over {n} bins");
    assert!(
        (chi_a - 1.0).abs() < band && (chi_b - 1.0).abs() < band,
        "χ²/dof {chi_a:.3} (file), {chi_b:.3} (cosine law) over {n} bins"
    );
}

#[test]
fn the_same_rays_in_three_formats_give_the_same_run() {
    let dir = tempfile::tempdir().unwrap();
    let rays = cosine_rays(3000, 3, true);
    std::fs::write(
        dir.path().join("r.tm25ray"),
        tm25::write(&rays, &FileSpectrum::PerRay, "r"),
    )
    .unwrap();
    std::fs::write(dir.path().join("r.dat"), zemax::write(&rays, "r")).unwrap();
    let mut text = String::from("x_mm,y_mm,z_mm,kx,ky,kz,flux_w,wavelength_nm\n");
    for r in &rays {
        text.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            r.pos[0],
            r.pos[1],
            r.pos[2],
            r.dir[0],
            r.dir[1],
            r.dir[2],
            r.flux,
            r.lambda_nm.unwrap()
        ));
    }
    std::fs::write(dir.path().join("r.csv"), text).unwrap();
    // The same flux for all (a TM-25 header's total is an f32, the text's the
    // rays' f64 sum).
    let flux = r#", "flux": { "w": 0.04 }"#;
    let means: Vec<Vec<f64>> = ["r.tm25ray", "r.csv"]
        .iter()
        .map(|f| {
            run_json_in(&device(f, flux, 40_000), dir.path(), Default::default())
                .result
                .stats
                .means()
                .to_vec()
        })
        .collect();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert!(bits(&means[0]) == bits(&means[1]), "TM-25 and text differ");
    // Zemax stores the wavelength in µm: the same rays up to one rounding of
    // λ (≈ 6e-5 nm, V(λ) within 1e-5).
    let z = run_json_in(
        &device("r.dat", flux, 40_000),
        dir.path(),
        Default::default(),
    );
    let zm = z.result.stats.means().to_vec();
    let w = z.result.layout.emitted(Unit::W);
    assert_eq!(
        zm[w], means[0][w],
        "Zemax: emitted W {} vs {}",
        zm[w], means[0][w]
    );
    for (a, b) in zm.iter().zip(&means[0]).filter(|(a, _)| a.is_finite()) {
        assert!(
            (a - b).abs() <= 1e-4 * b.abs().max(1e-12),
            "Zemax {a} vs TM-25 {b}"
        );
    }
    // Left out, the flux is the file's; lumens are exact over the rays.
    let total: f64 = rays.iter().map(|r| r.flux as f64).sum();
    let run = run_json_in(&device("r.csv", "", 40_000), dir.path(), Default::default());
    let emitted = run.result.stats.means()[w];
    assert!(
        (emitted - total).abs() < 1e-12 * total,
        "{emitted} vs {total}"
    );
    let lm = run.result.stats.get(run.result.layout.emitted(Unit::Lm));
    let k = KM_LM_PER_W
        * rays
            .iter()
            .map(|r| r.flux as f64 * photopic_v(r.lambda_nm.unwrap() as f64))
            .sum::<f64>()
        / total;
    assert!(
        (lm.mean - k * total).abs() <= 4.0 * lm.std_err,
        "{lm:?} vs {}",
        k * total
    );
}

#[test]
fn a_rays_wavelength_stays_with_its_direction() {
    // The bundled LED: blue in a cos²θ beam, phosphor Lambertian, so lm/W
    // falls with angle. The far field's lm/W per θ ring must follow the
    // file's own; drawing λ apart from the ray would flatten it.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("devices/rays/white-side-led.tm25ray");
    let data = ray_file::parse(&std::fs::read(&path).unwrap(), RayFormat::Tm25).unwrap();
    let dir = path.parent().unwrap();
    let run = run_json_in(
        &device("white-side-led.tm25ray", "", 400_000),
        dir,
        Default::default(),
    );
    let bins = &run.result.far_fields[0];
    let (mut w, mut lm) = (vec![0.0; bins.n_theta], vec![0.0; bins.n_theta]);
    for r in &data.rays {
        let d = glam::DVec3::new(r.dir[0] as f64, r.dir[1] as f64, r.dir[2] as f64).normalize();
        let j = bins.bin(d) / bins.n_phi;
        w[j] += r.flux as f64;
        lm[j] += r.flux as f64 * KM_LM_PER_W * photopic_v(r.lambda_nm.unwrap() as f64);
    }
    let ring = |u: Unit, j: usize| -> (f64, f64) {
        let (mut m, mut v) = (0.0, 0.0);
        for b in j * bins.n_phi..(j + 1) * bins.n_phi {
            let e = run.result.stats.get(run.result.layout.far_field(0, u, b));
            m += e.mean;
            v += e.std_err.powi(2);
        }
        (m, v.sqrt())
    };
    // The blue chip's light (V(450) is low) is concentrated on the axis.
    let (k_axis, k_edge) = (lm[1] / w[1], lm[7] / w[7]);
    assert!(
        k_edge > 1.15 * k_axis,
        "the file's lm/W rises with angle: {k_axis} vs {k_edge}"
    );
    for j in 1..8 {
        let (lm_sim, lm_se) = ring(Unit::Lm, j);
        let (w_sim, _) = ring(Unit::W, j);
        // Given the W drawn into the ring, its lm follows the file's lm/W there
        // (the W share itself is checked by the cosine test above).
        let want = w_sim * lm[j] / w[j];
        assert!(
            (lm_sim - want).abs() <= 4.0 * lm_se + 1e-9,
            "ring {j}: {lm_sim} ± {lm_se} lm vs {want} from the file's lm/W"
        );
    }
}

#[test]
fn bad_ray_files_are_refused_naming_the_field_and_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let good = tm25::write(&cosine_rays(10, 4, false), &FileSpectrum::None, "x");
    std::fs::write(dir.path().join("short.tm25ray"), &good[..good.len() - 3]).unwrap();
    std::fs::write(dir.path().join("ok.tm25ray"), &good).unwrap();
    std::fs::write(dir.path().join("odd.bin"), &good).unwrap();
    let spec = r#", "spectrum": { "type": "monochromatic", "wavelength_nm": 555 }"#;
    for (file, extra, want) in [
        (
            "short.tm25ray",
            spec,
            vec!["sources[0].file", "short.tm25ray", "promises 10 rays"],
        ),
        (
            "missing.tm25ray",
            spec,
            vec!["sources[0].file", "missing.tm25ray"],
        ),
        (
            "ok.tm25ray",
            "",
            vec!["sources[0].spectrum", "no spectral data"],
        ),
        (
            "odd.bin",
            spec,
            vec!["sources[0].format", "tm25, zemax or text"],
        ),
        (
            "ok.tm25ray",
            r#", "spectrum": { "type": "monochromatic", "wavelength_nm": 555 }, "flux": { "lm": -1 }"#,
            vec!["sources[0].flux.lm"],
        ),
    ] {
        let dev = dir.path().join("dev.json");
        std::fs::write(&dev, device(file, extra, 1000)).unwrap();
        let out = dir.path().join("out");
        let o = lg(&[
            "simulate",
            dev.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{file}: accepted");
        for w in want {
            assert!(err.contains(w), "{file}: {err:?} should say {w:?}");
        }
        assert!(!out.exists(), "{file}: no output on refusal");
    }
    // A file whose own spectrum the device repeats is refused too.
    let rays = cosine_rays(10, 4, true);
    std::fs::write(
        dir.path().join("l.tm25ray"),
        tm25::write(&rays, &FileSpectrum::PerRay, "l"),
    )
    .unwrap();
    let dev = dir.path().join("dev.json");
    std::fs::write(&dev, device("l.tm25ray", spec, 1000)).unwrap();
    let o = lg(&["check", dev.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("sources[0].spectrum")
            && err.contains("leave spectrum out"),
        "{err}"
    );
}

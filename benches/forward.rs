//! Forward-tracer benchmark: rays/s and segments/s per core on the bundled
//! edge-lit panel and on the bare benchmark slab, with a minimal scalar
//! free-flight kernel for the same slab measured side by side in this run
//! (the baseline the full tracer is compared with). Median of repeats.
//!
//!     cargo bench --bench forward [-- --quick]

use std::path::Path;
use std::time::Instant;

use lightguide::device::Device;
use lightguide::run::{RunOptions, simulate};
use lightguide::sampling::Rng;
use lightguide::scene::Scene;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Runs `device` `reps` times with `threads`; returns (median rays/s, median segments/s).
/// The forward core alone: luminance maps and cameras (the backward pass and
/// its deposits) are taken out, so these rows measure forward tracing only.
fn bench_device(path: &Path, rays: u64, threads: usize, reps: usize) -> (f64, f64) {
    bench_device_with(path, rays, threads, reps, |_| {})
}

fn bench_device_with(
    path: &Path,
    rays: u64,
    threads: usize,
    reps: usize,
    edit: impl Fn(&mut Device),
) -> (f64, f64) {
    let mut device = Device::load(path).unwrap_or_else(|e| panic!("{e}"));
    device.luminance_maps.clear();
    device.cameras.clear();
    edit(&mut device);
    let scene = Scene::build(&device, "bench").unwrap();
    let mut rps = Vec::new();
    let mut sps = Vec::new();
    for _ in 0..reps {
        let t = Instant::now();
        let r = simulate(
            &device,
            &scene,
            &RunOptions {
                rays: Some(rays),
                threads: Some(threads),
                ..Default::default()
            },
        )
        .unwrap();
        let s = t.elapsed().as_secs_f64();
        rps.push(rays as f64 / s);
        sps.push(r.counters.segments as f64 / s);
    }
    (median(rps), median(sps))
}

/// The bare slab with nothing but the physics, in one function: 100×60×4 mm,
/// n = 1.49 in vacuum, σ_s = 0.03, σ_a = 0.001 /mm, HG g = 0.7, a Lambertian
/// emitter covering the −x edge face, survival absorption, Fresnel (Rs+Rp)/2.
fn minimal_kernel(rays: u64, seed: u64) -> (u64, f64) {
    let (hx, hy, hz) = (50.0f64, 30.0f64, 2.0f64);
    let (ss, sa, g, n) = (0.03f64, 0.001f64, 0.7f64, 1.49f64);
    let st = ss + sa;
    let albedo = ss / st;
    let mut rng = Rng::stream(seed, 9, 0);
    let mut segments = 0u64;
    let mut out_top = 0.0;
    for _ in 0..rays {
        // Emit from the −x face (the 0.1 mm gap is empty space: start on the face).
        let mut p = [
            -hx,
            (rng.uniform() - 0.5) * 2.0 * hy,
            (rng.uniform() - 0.5) * 2.0 * hz,
        ];
        let ct = rng.uniform_open0().sqrt();
        let st_ = (1.0 - ct * ct).sqrt();
        let ph = 2.0 * std::f64::consts::PI * rng.uniform();
        let mut d = [ct, st_ * ph.cos(), st_ * ph.sin()];
        // Refract in through the −x face (normal −x).
        {
            let ci = d[0];
            let eta = 1.0 / n;
            let s2 = eta * eta * (1.0 - ci * ci);
            let cti = (1.0 - s2).sqrt();
            let (a, b, c, e) = (ci, n * cti, n * ci, cti);
            let rs = (a - b) / (a + b);
            let rp = (c - e) / (c + e);
            if rng.uniform() < 0.5 * (rs * rs + rp * rp) {
                continue;
            }
            d = [cti, eta * d[1], eta * d[2]];
        }
        loop {
            // Distance to the exit plane on each axis.
            let mut t_exit = f64::INFINITY;
            let mut axis = 0;
            for (k, h) in [hx, hy, hz].into_iter().enumerate() {
                if d[k] != 0.0 {
                    let t = ((if d[k] > 0.0 { h } else { -h }) - p[k]) / d[k];
                    if t < t_exit {
                        t_exit = t;
                        axis = k;
                    }
                }
            }
            segments += 1;
            let t_free = -rng.uniform_open0().ln() / st;
            if t_free < t_exit {
                for k in 0..3 {
                    p[k] += t_free * d[k];
                }
                if rng.uniform() >= albedo {
                    break;
                }
                // HG scattering about d.
                let u = rng.uniform();
                let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
                let c = (1.0 + g * g - s * s) / (2.0 * g);
                let sn = (1.0 - c * c).max(0.0).sqrt();
                let ph = 2.0 * std::f64::consts::PI * rng.uniform();
                let (sp, cp) = ph.sin_cos();
                let sign = 1.0f64.copysign(d[2]);
                let a = -1.0 / (sign + d[2]);
                let b = d[0] * d[1] * a;
                let e1 = [1.0 + sign * d[0] * d[0] * a, sign * b, -sign * d[0]];
                let e2 = [b, sign + d[1] * d[1] * a, -d[1]];
                d = [
                    sn * cp * e1[0] + sn * sp * e2[0] + c * d[0],
                    sn * cp * e1[1] + sn * sp * e2[1] + c * d[1],
                    sn * cp * e1[2] + sn * sp * e2[2] + c * d[2],
                ];
                continue;
            }
            for k in 0..3 {
                p[k] += t_exit * d[k];
            }
            let ci = d[axis].abs();
            let s2 = n * n * (1.0 - ci * ci);
            let r = if s2 >= 1.0 {
                1.0
            } else {
                let ct = (1.0 - s2).sqrt();
                let (a, b, c, e) = (n * ci, ct, ci, n * ct);
                let rs = (a - b) / (a + b);
                let rp = (c - e) / (c + e);
                0.5 * (rs * rs + rp * rp)
            };
            if rng.uniform() < r {
                d[axis] = -d[axis];
            } else {
                if axis == 2 && d[2] > 0.0 {
                    out_top += 1.0;
                }
                break;
            }
        }
    }
    (segments, out_top / rays as f64)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let reps = if quick { 3 } else { 5 };
    let scale = if quick { 1 } else { 4 };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("forward benchmark, {reps} repeats, medians; {cores} cores available");

    let mut kernel_sps = Vec::new();
    let mut kernel_eff = 0.0;
    for rep in 0..reps {
        let rays = 200_000 * scale as u64;
        let t = Instant::now();
        let (seg, eff) = minimal_kernel(rays, rep as u64);
        kernel_sps.push(seg as f64 / t.elapsed().as_secs_f64());
        kernel_eff = eff;
    }
    let kernel = median(kernel_sps);
    println!(
        "minimal scalar kernel, bare slab, 1 thread: {:.2} M segments/s (top-face fraction {kernel_eff:.4})",
        kernel / 1e6
    );

    for (name, rays) in [
        ("bare-slab", 200_000u64 * scale as u64),
        ("edge-lit-panel", 100_000 * scale as u64),
    ] {
        let path = root.join("devices").join(format!("{name}.json"));
        let (r1, s1) = bench_device(&path, rays, 1, reps);
        println!(
            "{name:>15}, 1 thread : {:>8.3} M rays/s  {:>7.2} M segments/s",
            r1 / 1e6,
            s1 / 1e6
        );
        if cores > 1 {
            let (rn, sn) = bench_device(&path, rays, cores, reps);
            println!(
                "{name:>15}, {cores} threads: {:>8.3} M rays/s  {:>7.2} M segments/s  (scaling {:.2}x)",
                rn / 1e6,
                sn / 1e6,
                rn / r1
            );
        }
    }

    // The tracer against the kernel, paired: each repeat runs one after the
    // other on the same rays' count, so the machine's drift (±20 % between
    // minutes here) falls out of the ratio; medians of the repeats' ratios.
    // The tracer counts two segments per ray the kernel does not (the gap
    // from the emitter to the face, and the escape to infinity), so the
    // ratio of rays/s is given too: it is the fairer one.
    let path = root.join("devices").join("bare-slab.json");
    let rays = 200_000 * scale as u64;
    let (mut by_seg, mut by_ray) = (Vec::new(), Vec::new());
    for rep in 0..3 * reps {
        let t = Instant::now();
        let (seg, _) = minimal_kernel(rays, 100 + rep as u64);
        let k = t.elapsed().as_secs_f64();
        let (r1, s1) = bench_device(&path, rays, 1, 1);
        by_seg.push(s1 / (seg as f64 / k));
        by_ray.push(r1 / (rays as f64 / k));
    }
    println!(
        "{:>15}  full tracer / minimal kernel, bare slab, 1 thread, {} paired repeats: {:.2} in segments/s, {:.2} in rays/s",
        "",
        3 * reps,
        median(by_seg),
        median(by_ray)
    );

    // What polarization costs: the same devices with Stokes tracing forced on
    // and off, 1 thread, side by side (HG: Fresnel Mueller chains only;
    // Rayleigh: the phase matrix too).
    use lightguide::device::PolarizationMode;
    use lightguide::media::{MediumOptics, Phase};
    for (name, rayleigh) in [
        ("bare-slab", false),
        ("bare-slab", true),
        ("edge-lit-panel", false),
    ] {
        let path = root.join("devices").join(format!("{name}.json"));
        let rays = 100_000u64 * scale as u64;
        let mut rates = Vec::new();
        for mode in [PolarizationMode::Off, PolarizationMode::On] {
            let (r, _) = bench_device_with(&path, rays, 1, reps, |d| {
                d.simulation.polarization = mode;
                if rayleigh {
                    for m in d.media.iter_mut() {
                        if let MediumOptics::Given { phase, .. } = &mut m.optics {
                            *phase = Phase::Rayleigh;
                        }
                    }
                }
            });
            rates.push(r);
        }
        let label = if rayleigh {
            format!("{name} (Rayleigh)")
        } else {
            name.to_string()
        };
        println!(
            "{label:>26}: scalar {:.3} M rays/s, Stokes {:.3} M rays/s, Stokes costs {:.2}x",
            rates[0] / 1e6,
            rates[1] / 1e6,
            rates[0] / rates[1]
        );
    }
}

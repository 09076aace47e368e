//! Parameter sweeps: a device file run over a grid of values set at JSON
//! paths (`media.diffuser.sigma_s=0.01..0.16:log:5`), one row of outputs per
//! grid point with standard errors.
//!
//! Every point is the device file with the values put in and validated like
//! any file (a bad value names the point and the JSON path). All points use
//! the same seed (common random numbers: differences between neighbours are
//! smoother than their errors suggest). Mie tables are tabulated once per
//! process and reused (device/validate.rs), so a concentration sweep of a
//! particle medium pays for Mie theory once.

use std::path::Path;

use serde_json::{Value, json};

use crate::Error;
use crate::device::Device;
use crate::run::{RunOptions, simulate};
use crate::scene::Scene;
use crate::tally::Unit;

/// One swept parameter: a JSON path and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub path: Vec<String>,
    pub spec: String,
    pub values: Vec<Value>,
}

impl Axis {
    pub fn name(&self) -> String {
        self.path.join(".")
    }

    /// The axis label of plots: the path and the unit of the device field
    /// it sets ("media.diffuser.sigma_s (1/mm)").
    pub fn label(&self) -> String {
        // `bodies.0.shape.size.2`: the field is the last key that is not an index.
        let key = self
            .path
            .iter()
            .rev()
            .find(|k| k.parse::<usize>().is_err())
            .map_or("", String::as_str);
        match unit_of(key) {
            Some(u) => format!("{} ({u})", self.name()),
            None => self.name(),
        }
    }
}

/// The unit of a device field by its name (devices/README.md); None for
/// pure numbers (reflectance, coverage, g, counts, indices).
pub fn unit_of(key: &str) -> Option<&'static str> {
    Some(match key {
        "sigma_s" | "sigma_a" | "per_mm" => "1/mm",
        "lm" => "lm",
        "w" => "W",
        "temperature_k" => "K",
        "radius_um" => "µm",
        "volume_fraction" => "volume fraction",
        k if k.ends_with("_mm")
            || k == "size"
            || k == "center"
            || k == "position"
            || k == "translate" =>
        {
            "mm"
        }
        k if k.ends_with("_nm") => "nm",
        k if k.ends_with("_deg") => "°",
        _ => return None,
    })
}

/// Parse `PATH=a..b:log:n`, `PATH=a..b:lin:n`, `PATH=a..b:n` or `PATH=v1,v2,…`.
pub fn parse_set(s: &str) -> Result<Axis, String> {
    let (path, vals) = s.split_once('=').ok_or_else(|| {
        format!("--set {s:?}: expected PATH=VALUES, e.g. media.diffuser.sigma_s=0.01..0.1:log:5")
    })?;
    let path: Vec<String> = path
        .trim()
        .replace('[', ".")
        .replace(']', "")
        .split('.')
        .filter(|p| !p.is_empty())
        .map(String::from)
        .collect();
    if path.is_empty() {
        return Err(format!("--set {s:?}: empty path"));
    }
    let bad = |why: &str| format!("--set {s:?}: {why}");
    let values = if let Some((range, rest)) = vals.split_once("..") {
        let a: f64 = range
            .trim()
            .parse()
            .map_err(|_| bad("range start is not a number"))?;
        let mut parts = rest.split(':');
        let b: f64 = parts
            .next()
            .unwrap_or("")
            .trim()
            .parse()
            .map_err(|_| bad("range end is not a number"))?;
        let (scale, n) = match (parts.next(), parts.next(), parts.next()) {
            (Some(n), None, None) => ("lin", n),
            (Some(k), Some(n), None) => (k, n),
            _ => return Err(bad("use a..b:n, a..b:lin:n or a..b:log:n")),
        };
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("the count is not a whole number"))?;
        if !(2..=1000).contains(&n) {
            return Err(bad("the count must lie in 2..1000"));
        }
        if !(a.is_finite() && b.is_finite()) {
            return Err(bad("range ends must be finite"));
        }
        match scale.trim() {
            "lin" => (0..n)
                .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
                .collect::<Vec<_>>(),
            "log" => {
                if !(a > 0.0 && b > 0.0) {
                    return Err(bad("a log range needs positive ends"));
                }
                (0..n)
                    .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
                    .collect()
            }
            o => return Err(bad(&format!("unknown scale {o:?}: lin or log"))),
        }
        .into_iter()
        .map(|x| json!(x))
        .collect()
    } else {
        vals.split(',')
            .map(|v| {
                let v = v.trim();
                serde_json::from_str::<Value>(v).unwrap_or_else(|_| Value::String(v.to_string()))
            })
            .collect()
    };
    Ok(Axis {
        path,
        spec: vals.to_string(),
        values,
    })
}

/// Put `value` at `path` in the device JSON (the last key may be new).
pub fn set_path(doc: &mut Value, path: &[String], value: Value) -> Result<(), String> {
    let mut cur = doc;
    for (k, key) in path.iter().enumerate() {
        let last = k + 1 == path.len();
        let here = if k == 0 {
            "the device".to_string()
        } else {
            path[..k].join(".")
        };
        cur = match cur {
            Value::Object(m) => {
                if !m.contains_key(key) {
                    if last {
                        m.insert(key.clone(), Value::Null);
                    } else {
                        let known: Vec<&str> = m.keys().map(String::as_str).collect();
                        return Err(format!(
                            "no key {key:?} in {here} (known: {})",
                            known.join(", ")
                        ));
                    }
                }
                m.get_mut(key).ok_or("unreachable")?
            }
            Value::Array(a) => {
                let n = a.len();
                let i: usize = key
                    .parse()
                    .map_err(|_| format!("{here} is a list: use an index 0..{n}, not {key:?}"))?;
                a.get_mut(i)
                    .ok_or_else(|| format!("{here} has {n} entries, no index {i}"))?
            }
            _ => return Err(format!("{here} is a value, it has no {key:?}")),
        };
    }
    *cur = value;
    Ok(())
}

pub struct SweepOptions {
    pub rays: Option<u64>,
    pub seed: Option<u64>,
    pub threads: Option<usize>,
    pub progress: bool,
}

/// The grid's points: every combination of the axes' values, the first axis fastest.
pub fn grid(axes: &[Axis]) -> Vec<Vec<Value>> {
    let total: usize = axes.iter().map(|a| a.values.len()).product();
    (0..total)
        .map(|mut k| {
            axes.iter()
                .map(|a| {
                    let v = a.values[k % a.values.len()].clone();
                    k /= a.values.len();
                    v
                })
                .collect()
        })
        .collect()
}

/// One output column: its name and per point (mean, SE).
pub struct Column {
    pub name: String,
    pub values: Vec<(f64, f64)>,
}

pub struct SweepResult {
    pub axes: Vec<Axis>,
    pub points: Vec<Vec<Value>>,
    pub columns: Vec<Column>,
    pub wall_s: Vec<f64>,
}

pub fn run(device_path: &Path, axes: Vec<Axis>, opts: &SweepOptions) -> Result<SweepResult, Error> {
    let text = crate::device::Device::read_text(device_path)?;
    let base: Value =
        serde_json::from_str(&text).map_err(|e| Error::json(device_path.display(), e))?;
    let dir = device_path.parent().unwrap_or(Path::new("."));
    let points = grid(&axes);
    let mut columns: Vec<Column> = Vec::new();
    let mut wall_s = Vec::new();
    for (k, point) in points.iter().enumerate() {
        let mut doc = base.clone();
        let label: Vec<String> = axes
            .iter()
            .zip(point)
            .map(|(a, v)| format!("{}={v}", a.name()))
            .collect();
        for (a, v) in axes.iter().zip(point) {
            set_path(&mut doc, &a.path, v.clone())
                .map_err(|e| Error::option(format!("--set {}", a.name()), e))?;
        }
        let file = format!("{} [{}]", device_path.display(), label.join(", "));
        let device = Device::from_json(&doc.to_string(), &file, dir)?;
        let scene = Scene::build(&device, &file)?;
        let r = simulate(
            &device,
            &scene,
            &RunOptions {
                rays: opts.rays,
                seed: opts.seed,
                threads: opts.threads,
                ..Default::default()
            },
        )?;
        if opts.progress {
            eprintln!(
                "  point {}/{}: {}  ({:.1} s)",
                k + 1,
                points.len(),
                label.join(", "),
                r.wall_s
            );
        }
        wall_s.push(r.wall_s);
        let mut row: Vec<(String, (f64, f64))> = Vec::new();
        if r.emitting_face.is_some() {
            let e = r.stats.get(r.layout.efficiency(Unit::W));
            row.push(("efficiency".into(), (e.mean, e.std_err)));
        }
        for (k, ff) in device.far_fields.iter().enumerate() {
            let flux = r.stats.get(r.layout.far_field_total(k, Unit::Lm));
            row.push((
                format!("far_field_{}_lm", ff.name),
                (flux.mean, flux.std_err),
            ));
            // The face-averaged luminance along the normal (the cap bin).
            if let Some(v) = crate::results::viewing::viewing_angle(&device, &r, k) {
                let c = &v.horizontal;
                if let Some(j) = c.theta_deg.iter().position(|t| *t == 0.0) {
                    let l = c.luminance_cd_m2[j];
                    row.push((
                        format!("far_field_{}_normal_cd_m2", ff.name),
                        (l.mean, l.std_err),
                    ));
                }
            }
        }
        for (m, g) in r.maps.iter().enumerate() {
            if g.face_grid().is_none() {
                continue;
            }
            let u = crate::results::uniformity(g, &r, m);
            for (key, x) in u.named() {
                row.push((format!("{}_{key}", g.name), (x.mean, x.std_err)));
            }
            if r.plan.gives_colour() {
                let c = crate::results::colour::map_colour(g, &r, m);
                for (key, x) in [("u_prime", c.mean.u_prime), ("v_prime", c.mean.v_prime)] {
                    row.push((format!("{}_{key}", g.name), (x.mean, x.std_err)));
                }
                for (key, raw, corrected) in c.named() {
                    row.push((format!("{}_{key}", g.name), (raw.mean, raw.std_err)));
                    row.push((
                        format!("{}_{key}_bias_corrected", g.name),
                        (corrected.mean, corrected.std_err),
                    ));
                }
            }
        }
        for m in crate::results::illuminance::illuminance_summaries(&r) {
            for (key, x) in [
                ("mean_illuminance_lx", m.mean_illuminance_lx),
                ("min_over_max", m.min_over_max),
                ("min_over_avg", m.min_over_avg),
                ("cv", m.cv),
                ("vesa_9_point", m.vesa_9_point),
            ] {
                row.push((format!("{}_{key}", m.name), (x.mean, x.std_err)));
            }
        }
        for st in crate::results::films::stack_summaries(&scene.stacks, &r) {
            let face = st.face.replace('.', "_");
            row.push((
                format!("films_{face}_usable_lm"),
                (st.usable_lm.mean, st.usable_lm.std_err),
            ));
            for (key, x) in [
                ("recycled_fraction", st.recycled_fraction),
                ("recycling_gain", st.recycling_gain),
            ] {
                row.push((format!("films_{face}_{key}"), (x.mean, x.std_err)));
            }
            if let Some(d) = st.rear_polarizer.and_then(|p| p.dolp) {
                row.push((format!("films_{face}_rear_dolp"), (d.mean, d.std_err)));
            }
        }
        // Points may differ in what they report (a film switched off, a
        // stack gone): columns by name, in order of first appearance, a
        // point without one reading NaN (written empty).
        for (name, v) in row {
            let c = match columns.iter().position(|c| c.name == name) {
                Some(c) => c,
                None => {
                    columns.push(Column {
                        name,
                        values: vec![(f64::NAN, f64::NAN); k],
                    });
                    columns.len() - 1
                }
            };
            columns[c].values.push(v);
        }
        for c in &mut columns {
            c.values.resize(k + 1, (f64::NAN, f64::NAN));
        }
    }
    Ok(SweepResult {
        axes,
        points,
        columns,
        wall_s,
    })
}

impl SweepResult {
    pub fn csv(&self) -> Vec<u8> {
        let mut s = String::new();
        let mut head: Vec<String> = self.axes.iter().map(Axis::name).collect();
        for c in &self.columns {
            head.push(c.name.clone());
            head.push(format!("{}_std_err", c.name));
        }
        head.push("wall_s".into());
        s.push_str(&head.join(","));
        s.push('\n');
        for (k, p) in self.points.iter().enumerate() {
            let mut row: Vec<String> = p
                .iter()
                .map(|v| match v {
                    Value::String(t) => t.clone(),
                    o => o.to_string(),
                })
                .collect();
            let num = |x: f64, digits: usize| {
                if x.is_finite() {
                    format!("{x:.digits$e}")
                } else {
                    String::new()
                }
            };
            for c in &self.columns {
                row.push(num(c.values[k].0, 6));
                row.push(num(c.values[k].1, 3));
            }
            row.push(format!("{:.3}", self.wall_s[k]));
            s.push_str(&row.join(","));
            s.push('\n');
        }
        s.into_bytes()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_specs_and_paths() {
        let a = parse_set("media.diffuser.sigma_s=0.01..1:log:3").unwrap();
        assert_eq!(a.path, ["media", "diffuser", "sigma_s"]);
        let v: Vec<f64> = a.values.iter().map(|v| v.as_f64().unwrap()).collect();
        assert!(
            (v[0] - 0.01).abs() < 1e-15 && (v[1] - 0.1).abs() < 1e-15 && (v[2] - 1.0).abs() < 1e-15
        );
        let b = parse_set("bodies[0].shape.size.2=2..4:3").unwrap();
        assert_eq!(b.path, ["bodies", "0", "shape", "size", "2"]);
        assert_eq!(b.values, vec![json!(2.0), json!(3.0), json!(4.0)]);
        let c = parse_set("simulation.absorption=survival,weight").unwrap();
        assert_eq!(c.values, vec![json!("survival"), json!("weight")]);
        for bad in [
            "nopath",
            "x=1..2:log",
            "x=0..1:log:3",
            "x=1..2:cubic:3",
            "x=1..2:1",
        ] {
            assert!(parse_set(bad).is_err(), "{bad}");
        }
        let mut doc = json!({ "media": { "d": { "sigma_s": 0.1 } }, "bodies": [{ "shape": { "size": [1, 2, 3] } }] });
        set_path(&mut doc, &b.path, json!(9)).unwrap();
        assert_eq!(doc["bodies"][0]["shape"]["size"][2], 9);
        let e = set_path(
            &mut doc,
            &["media".into(), "x".into(), "sigma_s".into()],
            json!(1),
        )
        .unwrap_err();
        assert!(e.contains("known: d"), "{e}");
        assert!(
            set_path(
                &mut doc,
                &["bodies".into(), "3".into(), "x".into()],
                json!(1)
            )
            .is_err()
        );
        // Grid: first axis fastest.
        let g = grid(&[
            parse_set("a=1,2").unwrap(),
            parse_set("b=10,20,30").unwrap(),
        ]);
        assert_eq!(g.len(), 6);
        assert_eq!(g[0], vec![json!(1), json!(10)]);
        assert_eq!(g[1], vec![json!(2), json!(10)]);
        assert_eq!(g[2], vec![json!(1), json!(20)]);
    }

    #[test]
    fn plot_labels_carry_the_fields_unit() {
        let label = |set: &str| parse_set(set).unwrap().label();
        assert_eq!(label("media.m.sigma_s=0.01,0.02"), "media.m.sigma_s (1/mm)");
        assert_eq!(
            label("bodies.0.shape.size.2=2,4"),
            "bodies.0.shape.size.2 (mm)"
        );
        assert_eq!(label("sources.0.flux.lm=10,20"), "sources.0.flux.lm (lm)");
        assert_eq!(
            label("observers.0.forward_cone_deg=5,10"),
            "observers.0.forward_cone_deg (°)"
        );
        assert_eq!(label("media.m.phase.g=0.5,0.7"), "media.m.phase.g");
    }
}

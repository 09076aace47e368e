//! Bodies: shapes (boxes, OBJ mesh placements; scene/meshes.rs reads them),
//! face finishes and printed-dot coverage tables.

use super::*;
use crate::device::MeshSpec;
use crate::optics::Printing;
use crate::optics::printed_dots::{Dot, PrintedDots};

impl Ctx {
    pub(super) fn shape(&self, path: &str, s: &RawShape) -> R<Shape> {
        match s {
            RawShape::Box { center, size } => {
                let c = self.vec3(&format!("{path}.center"), *center)?;
                for (i, v) in size.iter().enumerate() {
                    self.positive(&format!("{path}.size[{i}]"), *v)?;
                }
                Ok(Shape::Box(AaBox::from_center_size(
                    c,
                    DVec3::from_array(*size),
                )))
            }
            RawShape::Mesh {
                file,
                scale,
                translate,
            } => {
                let scale = match scale {
                    Some(s) => self.positive(&format!("{path}.scale"), *s)?,
                    None => 1.0,
                };
                let translate = match translate {
                    Some(t) => self.vec3(&format!("{path}.translate"), *t)?,
                    None => DVec3::ZERO,
                };
                // Read, parsed and checked closed when the scene is built
                // (scene/meshes.rs), which names this field in its errors.
                Ok(Shape::Mesh(MeshSpec {
                    file: file.clone(),
                    path: self.resolve_file(file),
                    scale,
                    translate,
                }))
            }
        }
    }

    pub(super) fn finish(&self, path: &str, f: &RawFinish, tables: &mut Tables) -> R<Finish> {
        Ok(match f {
            RawFinish::Fresnel => Finish::Fresnel,
            RawFinish::Mirror { reflectance } => Finish::Mirror {
                reflectance: self.reflectance(
                    &format!("{path}.reflectance"),
                    reflectance,
                    tables,
                )?,
            },
            RawFinish::Lambertian { reflectance } => Finish::Lambertian {
                reflectance: self.reflectance(
                    &format!("{path}.reflectance"),
                    reflectance,
                    tables,
                )?,
            },
            RawFinish::Absorber => Finish::Absorber,
            RawFinish::Abg { a, b, g, specular } => {
                let m = crate::optics::abg::Abg::new(*a, *b, *g, specular.unwrap_or(0.0))
                    .or_else(|e| self.err(path, e))?;
                tables.scatter.push(crate::optics::scatter::Scatter::Abg(m));
                Finish::Scatter {
                    model: (tables.scatter.len() - 1) as u32,
                }
            }
            RawFinish::Bsdf { file } => {
                let t = self.bsdf_file(&format!("{path}.file"), file)?;
                tables
                    .scatter
                    .push(crate::optics::scatter::Scatter::Table(t));
                Finish::Scatter {
                    model: (tables.scatter.len() - 1) as u32,
                }
            }
            RawFinish::Dots { .. } => {
                return self.err(path, "printed dots go on box faces (`faces`)");
            }
        })
    }

    /// Dot coverage: a number (uniform), {"axis": "u"|"v", "values": [...]}
    /// (cells along one face axis), or {"cells": [nu, nv], "values": [...]}
    /// (first index fastest); each value in [0, 1].
    pub(super) fn coverage(&self, path: &str, c: &RawCoverage) -> R<([usize; 2], Vec<f64>)> {
        let (cells, values) = match c {
            RawCoverage::Uniform(x) => ([1, 1], vec![*x]),
            RawCoverage::Axis(RawCoverageAxis { axis, values }) => {
                match self.choice(&format!("{path}.axis"), axis)? {
                    RawFaceAxis::U => ([values.len(), 1], values.clone()),
                    RawFaceAxis::V => ([1, values.len()], values.clone()),
                }
            }
            RawCoverage::Grid(RawCoverageGrid { cells, values }) => {
                ([cells[0] as usize, cells[1] as usize], values.clone())
            }
            RawCoverage::File(_) => {
                return self.err(path, "a dot file is read by `dot_file`, not as a table");
            }
        };
        if cells[0] == 0 || cells[1] == 0 || cells[0] * cells[1] > 1_000_000 {
            return self.err(format!("{path}.cells"), "need 1..1e6 cells");
        }
        if values.len() != cells[0] * cells[1] {
            return self.err(
                format!("{path}.values"),
                format!(
                    "{} values for {}×{} cells",
                    values.len(),
                    cells[0],
                    cells[1]
                ),
            );
        }
        if let Some(k) = values
            .iter()
            .position(|x| !(x.is_finite() && (0.0..=1.0).contains(x)))
        {
            return self.err(
                format!("{path}.values[{k}]"),
                format!("coverage must lie in 0..1, got {}", values[k]),
            );
        }
        Ok((cells, values))
    }

    /// Dots one by one from a CSV (`lightguide dots` writes one): columns
    /// u_mm, v_mm, diameter_mm by name, '#' lines skipped; every centre on
    /// the face (of edge vectors u, v), every diameter positive and finite.
    /// A mistake names the file and its line.
    /// A measured BRDF table: columns theta_in_deg, theta_out_deg,
    /// dphi_deg, brdf_per_sr on a full grid (optics/bsdf_table.rs).
    pub(super) fn bsdf_file(
        &self,
        path: &str,
        file: &str,
    ) -> R<crate::optics::bsdf_table::BsdfTable> {
        let (shown, rows) = self.named_csv(
            path,
            file,
            &["theta_in_deg", "theta_out_deg", "dphi_deg", "brdf_per_sr"],
        )?;
        let rows: Vec<[f64; 4]> = rows.iter().map(|(_, r)| [r[0], r[1], r[2], r[3]]).collect();
        crate::optics::bsdf_table::BsdfTable::new(&rows, file.to_string())
            .or_else(|e| self.err(path, format!("{shown}: {e}")))
    }

    fn dot_file(&self, path: &str, file: &str, u: DVec3, v: DVec3) -> R<Vec<Dot>> {
        let (shown, rows) = self.named_csv(path, file, &["u_mm", "v_mm", "diameter_mm"])?;
        let size = [u.length(), v.length()];
        let mut dots = Vec::new();
        for (line, r) in rows {
            let (a, b, d) = (r[0], r[1], r[2]);
            if !(d > 0.0) {
                return self.err(
                    path,
                    format!("{shown} line {line}: diameter_mm must be positive, got {d}"),
                );
            }
            if !((0.0..=size[0]).contains(&a) && (0.0..=size[1]).contains(&b)) {
                return self.err(
                    path,
                    format!(
                        "{shown} line {line}: the centre ({a}, {b}) mm lies off the face (0..{}, 0..{} mm along u, v)",
                        size[0], size[1]
                    ),
                );
            }
            if d > size[0].min(size[1]) {
                return self.err(
                    path,
                    format!("{shown} line {line}: a dot of {d} mm is wider than the face"),
                );
            }
            dots.push(Dot {
                u_mm: a,
                v_mm: b,
                radius_mm: 0.5 * d,
            });
        }
        if dots.is_empty() {
            return self.err(path, format!("{shown}: no dots"));
        }
        Ok(dots)
    }

    /// The bodies in file order, and the printed-dot coverage tables their faces use.
    pub(super) fn bodies(
        &self,
        raw: &[RawBody],
        material: &dyn Fn(&str, &str) -> R<IndexModel>,
        medium_names: &[String],
    ) -> R<(Vec<BodyDef>, Vec<Printing>, Tables)> {
        if raw.is_empty() {
            return self.err("bodies", "a device needs at least one body");
        }
        let mut seen = HashSet::new();
        let mut bodies = Vec::new();
        let mut patterns: Vec<Printing> = Vec::new();
        let mut tables = Tables::default();
        for (i, b) in raw.iter().enumerate() {
            let path = format!("bodies[{i}]");
            if b.name.is_empty() || b.name.contains('.') {
                return self.err(
                    format!("{path}.name"),
                    "must be non-empty and contain no '.'",
                );
            }
            if !seen.insert(b.name.clone()) {
                return self.err(
                    format!("{path}.name"),
                    format!("duplicate body name {:?}", b.name),
                );
            }
            let shape = self.shape(&format!("{path}.shape"), &b.shape)?;
            let n_faces = match shape {
                Shape::Box(_) => 6,
                Shape::Mesh { .. } => 1,
            };
            let base = match &b.finish {
                Some(RawFinish::Dots { .. }) => {
                    return self.err(
                        format!("{path}.finish"),
                        "printed dots go on one box face: put them in `faces`, e.g. faces.-z",
                    );
                }
                Some(f) => self.finish(&format!("{path}.finish"), f, &mut tables)?,
                None => Finish::Fresnel,
            };
            let mut finishes = vec![base; n_faces];
            if !b.faces.is_empty() && n_faces == 1 {
                return self.err(
                    format!("{path}.faces"),
                    "per-face finishes apply to boxes only; use `finish` for a mesh",
                );
            }
            for (key, f) in &b.faces {
                let fpath = format!("{path}.faces.{key}");
                let Some(face) = BoxFace::from_name(key) else {
                    return self.err(
                        fpath,
                        format!("unknown face {key:?}; valid: {}", names(BoxFace::NAMES)),
                    );
                };
                finishes[face as usize] = match (f, &shape) {
                    (
                        RawFinish::Dots {
                            reflectance,
                            coverage,
                        },
                        Shape::Box(bx),
                    ) => self.printed_face(
                        &fpath,
                        reflectance,
                        coverage,
                        bx,
                        face,
                        &mut patterns,
                        &mut tables,
                    )?,
                    _ => self.finish(&fpath, f, &mut tables)?,
                };
            }
            let transmissive = finishes.iter().any(|f| !f.is_opaque());
            let index = match (&b.material, transmissive) {
                (Some(m), _) => Some(material(&format!("{path}.material"), m)?),
                (None, false) => None,
                (None, true) => {
                    return self.err(
                        format!("{path}.material"),
                        "required: the body has a fresnel (transmissive) face",
                    );
                }
            };
            let medium = match &b.medium {
                None => None,
                Some(m) => {
                    let Some(k) = medium_names.iter().position(|x| x == m) else {
                        return self.err(
                            format!("{path}.medium"),
                            format!("no medium named {m:?}; known: {}", names(medium_names)),
                        );
                    };
                    if !transmissive && b.material.is_none() {
                        return self.err(
                            format!("{path}.medium"),
                            "an opaque body (no fresnel face) holds a medium only as an enclosure (a room): give it a material for its interior, and put the sources or cameras inside",
                        );
                    }
                    Some(k)
                }
            };
            let films = self.face_films(&path, b, &shape, &finishes, material)?;
            bodies.push(BodyDef {
                name: b.name.clone(),
                shape,
                index,
                material: b.material.clone(),
                medium,
                finishes,
                films,
            });
        }
        Ok((bodies, patterns, tables))
    }

    /// Printed dots on box face `face`: a coverage table or a dot file (its
    /// pattern pushed onto `patterns`), and the dots' reflectance.
    #[allow(clippy::too_many_arguments)]
    fn printed_face(
        &self,
        fpath: &str,
        reflectance: &RawFraction,
        coverage: &RawCoverage,
        bx: &AaBox,
        face: BoxFace,
        patterns: &mut Vec<Printing>,
        tables: &mut Tables,
    ) -> R<Finish> {
        let (origin, u, v) = bx.face_frame(face as usize);
        let cpath = format!("{fpath}.coverage");
        patterns.push(match coverage {
            RawCoverage::File(RawCoverageFile { file }) => {
                let dots = self.dot_file(&format!("{cpath}.file"), file, u, v)?;
                Printing::Dots(PrintedDots::new(origin, u, v, dots, file.clone()))
            }
            _ => {
                let (cells, values) = self.coverage(&cpath, coverage)?;
                Printing::Coverage(crate::optics::CoveragePattern {
                    origin,
                    u,
                    v,
                    cells,
                    values,
                })
            }
        });
        Ok(Finish::Dots {
            reflectance: self.reflectance(&format!("{fpath}.reflectance"), reflectance, tables)?,
            pattern: (patterns.len() - 1) as u32,
        })
    }

    /// The film stacks over a body's faces: box faces only, each over a
    /// transmissive (fresnel) face.
    fn face_films(
        &self,
        path: &str,
        b: &RawBody,
        shape: &Shape,
        finishes: &[Finish],
        material: &dyn Fn(&str, &str) -> R<IndexModel>,
    ) -> R<Vec<crate::device::FaceFilms>> {
        let mut films = Vec::new();
        for (key, stack) in &b.films {
            let fpath = format!("{path}.films.{key}");
            if !matches!(shape, Shape::Box(_)) {
                return self.err(
                    format!("{path}.films"),
                    "film stacks go over box faces; this body is a mesh",
                );
            }
            let Some(face) = BoxFace::from_name(key) else {
                return self.err(
                    fpath,
                    format!("unknown face {key:?}; valid: {}", names(BoxFace::NAMES)),
                );
            };
            if finishes[face as usize] != Finish::Fresnel {
                return self.err(
                    fpath,
                    format!(
                        "films lie over a transmissive (fresnel) face; {key} is {}",
                        finishes[face as usize].describe()
                    ),
                );
            }
            let stack = self.films(&fpath, stack, material)?;
            if !stack.is_empty() {
                films.push(crate::device::FaceFilms {
                    face: face as usize,
                    films: stack,
                });
            }
        }
        Ok(films)
    }
}

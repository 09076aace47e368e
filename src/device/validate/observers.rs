//! Observers: far fields, luminance maps and cameras, their estimator
//! choices, kernel schedules and face references.

use super::*;

impl Ctx {
    /// Observer names are unique and non-empty (they name output files).
    pub(super) fn unique_observer(
        &self,
        seen: &mut HashSet<String>,
        path: &str,
        name: &str,
    ) -> R<()> {
        if name.is_empty() || !seen.insert(name.to_string()) {
            return self.err(
                format!("{path}.name"),
                format!("observer names must be unique and non-empty: {name:?}"),
            );
        }
        Ok(())
    }

    pub(super) fn alpha(&self, path: &str, a: Option<f64>) -> R<f64> {
        let a = a.unwrap_or(0.7);
        if !(a.is_finite() && a > 0.0 && a <= 1.0) {
            return self.err(
                path,
                format!("must lie in (0, 1] (1: fixed radius), got {a}"),
            );
        }
        Ok(a)
    }

    /// Backward rays per cell or pixel per batch: 1..10000 (default `default`).
    pub(super) fn queries(&self, path: &str, q: Option<u32>, default: u32) -> R<u32> {
        let q = q.unwrap_or(default);
        if !(1..=10_000).contains(&q) {
            return self.err(path, "must lie in 1..10000");
        }
        Ok(q)
    }

    /// Diffuse bounces a backward ray follows before its surface query: ≤ 16.
    pub(super) fn surface_depth(&self, path: &str, d: Option<u32>) -> R<u32> {
        let d = d.unwrap_or(0);
        if d > 16 {
            return self.err(path, "must be ≤ 16");
        }
        Ok(d)
    }

    /// `forward` (the forward-only cone estimate alone) exists for face maps only.
    pub(super) fn estimator_choice(
        &self,
        path: &str,
        e: Option<&str>,
        allow_forward: bool,
    ) -> R<EstimatorChoice> {
        let e: EstimatorChoice = match e {
            Some(s) => self.choice(path, s)?,
            None => EstimatorChoice::Auto,
        };
        if !allow_forward && matches!(e, EstimatorChoice::Forward | EstimatorChoice::Column) {
            return self.err(
                path,
                "\"forward\" and \"column\" are for face maps only; valid here: auto, point, beam, both, ray",
            );
        }
        Ok(e)
    }

    pub(super) fn face_ref(&self, path: &str, s: &str, bodies: &[BodyDef]) -> R<FaceRef> {
        let (body, face) = match s.split_once('.') {
            Some((b, f)) => (b, Some(f)),
            None => (s, None),
        };
        let Some(bi) = bodies.iter().position(|b| b.name == body) else {
            return self.err(
                path,
                format!(
                    "no body named {body:?}; known: {}",
                    names(bodies.iter().map(|b| b.name.as_str()))
                ),
            );
        };
        match (&bodies[bi].shape, face) {
            (Shape::Box(_), Some(f)) => match BoxFace::from_name(f) {
                Some(face) => Ok(FaceRef {
                    body: bi,
                    local: face as usize,
                }),
                None => self.err(
                    path,
                    format!("unknown face {f:?}; valid: {}", names(BoxFace::NAMES)),
                ),
            },
            (Shape::Box(_), None) => self.err(
                path,
                format!("name a face of box {body:?}, e.g. \"{body}.+z\""),
            ),
            (Shape::Mesh { .. }, None) => Ok(FaceRef { body: bi, local: 0 }),
            (Shape::Mesh { .. }, Some(_)) => {
                self.err(path, format!("{body:?} is a mesh: name it without a face"))
            }
        }
    }

    /// Far fields, luminance maps, cameras and illuminance maps, names
    /// unique; a far field's axis defaults to the emitting face's outward normal.
    pub(super) fn observers(
        &self,
        raw: &[RawObserver],
        bodies: &[BodyDef],
        emitting_face: Option<FaceRef>,
    ) -> R<Observers> {
        let default_axis = emitting_face
            .and_then(|f| match bodies[f.body].shape {
                Shape::Box(_) => Some(BoxFace::ALL[f.local].normal()),
                Shape::Mesh { .. } => None,
            })
            .unwrap_or(DVec3::Z);
        let mut seen = HashSet::new();
        let mut far_fields = Vec::new();
        let mut luminance_maps = Vec::new();
        let mut cameras = Vec::new();
        let mut illuminance_maps = Vec::new();
        for (i, o) in raw.iter().enumerate() {
            let path = format!("observers[{i}]");
            match o {
                RawObserver::Camera { .. } => cameras.push(self.camera(&path, o, &mut seen)?),
                RawObserver::LuminanceMap { .. } => {
                    luminance_maps.push(self.luminance_map(&path, o, bodies, &mut seen)?)
                }
                RawObserver::FarField { .. } => {
                    far_fields.push(self.far_field(&path, o, default_axis, bodies, &mut seen)?)
                }
                RawObserver::IlluminanceMap { .. } => {
                    illuminance_maps.push(self.illuminance_map(&path, o, bodies, &mut seen)?)
                }
            }
        }
        Ok(Observers {
            far_fields,
            luminance_maps,
            cameras,
            illuminance_maps,
        })
    }

    fn illuminance_map(
        &self,
        path: &str,
        o: &RawObserver,
        bodies: &[BodyDef],
        seen: &mut HashSet<String>,
    ) -> R<IlluminanceMapDef> {
        let RawObserver::IlluminanceMap {
            name,
            face,
            rectangle,
            cells,
        } = o
        else {
            return self.err(path, "internal: not an illuminance map");
        };
        self.unique_observer(seen, path, name)?;
        let cells = [cells[0] as usize, cells[1] as usize];
        if cells[0] == 0 || cells[1] == 0 || cells[0] * cells[1] > 4_000_000 {
            return self.err(format!("{path}.cells"), "need 1..4e6 cells in all");
        }
        let (face, origin, u, v, normal) = match (face, rectangle) {
            (Some(f), None) => {
                let (f, [origin, u, v, normal, _]) = self.map_face(path, f, None, bodies)?;
                (Some(f), origin, u, v, normal)
            }
            (None, Some(r)) => {
                let at = format!("{path}.rectangle");
                let center = self.vec3(&format!("{at}.center"), r.center)?;
                let normal = self.unit(&format!("{at}.normal"), r.normal)?;
                let size = [
                    self.positive(&format!("{at}.size[0]"), r.size[0])?,
                    self.positive(&format!("{at}.size[1]"), r.size[1])?,
                ];
                let guess = match r.u_axis {
                    Some(a) => self.unit(&format!("{at}.u_axis"), a)?,
                    None if normal.x.abs() > 0.9 => DVec3::Y,
                    None => DVec3::X,
                };
                let along = guess - guess.dot(normal) * normal;
                if along.length() < 1e-3 {
                    return self.err(format!("{at}.u_axis"), "must not be along the normal");
                }
                let u_hat = along.normalize();
                let v_hat = normal.cross(u_hat);
                let (u, v) = (size[0] * u_hat, size[1] * v_hat);
                (None, center - 0.5 * (u + v), u, v, normal)
            }
            _ => {
                return self.err(
                    path,
                    "give either \"face\" (a box face) or \"rectangle\" (a free one), not both",
                );
            }
        };
        Ok(IlluminanceMapDef {
            path: path.to_string(),
            name: name.clone(),
            face,
            origin,
            u,
            v,
            normal,
            cells,
        })
    }

    fn camera(&self, path: &str, o: &RawObserver, seen: &mut HashSet<String>) -> R<CameraDef> {
        let RawObserver::Camera {
            name,
            position,
            look_at,
            up,
            fov_deg,
            resolution,
            radius_mm,
            queries_per_pixel,
            estimator,
            surface_depth,
            progressive_alpha,
        } = o
        else {
            return self.err(path, "internal: not a camera");
        };
        let progressive_alpha =
            self.alpha(&format!("{path}.progressive_alpha"), *progressive_alpha)?;
        self.unique_observer(seen, path, name)?;
        let (position, dist, [forward, right, up]) =
            self.camera_frame(path, *position, *look_at, *up)?;
        let (tan_half_fov, res) = self.camera_grid(path, *fov_deg, *resolution)?;
        // Default radius: two pixel footprints at the look-at distance.
        let radius_mm = match radius_mm {
            Some(r) => self.radius(&format!("{path}.radius_mm"), *r)?,
            None => 2.0 * 2.0 * dist * tan_half_fov / res[1] as f64,
        };
        let queries_given = queries_per_pixel.is_some();
        let queries_per_pixel =
            self.queries(&format!("{path}.queries_per_pixel"), *queries_per_pixel, 1)?;
        let estimator =
            self.estimator_choice(&format!("{path}.estimator"), estimator.as_deref(), false)?;
        let surface_depth = self.surface_depth(&format!("{path}.surface_depth"), *surface_depth)?;
        Ok(CameraDef {
            path: path.to_string(),
            name: name.clone(),
            position,
            forward,
            right,
            up,
            tan_half_fov,
            resolution: res,
            radius_mm,
            queries_per_pixel,
            queries_given,
            estimator,
            surface_depth,
            progressive_alpha,
        })
    }

    fn luminance_map(
        &self,
        path: &str,
        o: &RawObserver,
        bodies: &[BodyDef],
        seen: &mut HashSet<String>,
    ) -> R<LuminanceMapDef> {
        let RawObserver::LuminanceMap {
            name,
            face,
            view,
            cells,
            radius_mm,
            queries_per_cell,
            estimator,
            forward_cone_deg,
            surface_depth,
            progressive_alpha,
        } = o
        else {
            return self.err(path, "internal: not a luminance map");
        };
        let progressive_alpha =
            self.alpha(&format!("{path}.progressive_alpha"), *progressive_alpha)?;
        self.unique_observer(seen, path, name)?;
        let (f, [origin, u, v, normal, view]) = self.map_face(path, face, *view, bodies)?;
        let cells_u = [cells[0] as usize, cells[1] as usize];
        if cells_u[0] == 0 || cells_u[1] == 0 || cells_u[0] * cells_u[1] > 4_000_000 {
            return self.err(format!("{path}.cells"), "need 1..4e6 cells in all");
        }
        let pitch = (u.length() / cells_u[0] as f64).min(v.length() / cells_u[1] as f64);
        let radius_mm = match radius_mm {
            Some(r) => self.radius(&format!("{path}.radius_mm"), *r)?,
            None => 0.5 * pitch,
        };
        let queries_given = queries_per_cell.is_some();
        let queries_per_cell =
            self.queries(&format!("{path}.queries_per_cell"), *queries_per_cell, 4)?;
        let estimator =
            self.estimator_choice(&format!("{path}.estimator"), estimator.as_deref(), true)?;
        let forward_cone_deg = self.forward_cone(path, *forward_cone_deg, estimator)?;
        let surface_depth = self.surface_depth(&format!("{path}.surface_depth"), *surface_depth)?;
        Ok(LuminanceMapDef {
            path: path.to_string(),
            name: name.clone(),
            face: f,
            origin,
            u,
            v,
            normal,
            view,
            cells: cells_u,
            radius_mm,
            queries_per_cell,
            queries_given,
            estimator,
            forward_cone_deg,
            surface_depth,
            progressive_alpha,
        })
    }

    fn far_field(
        &self,
        path: &str,
        o: &RawObserver,
        default_axis: DVec3,
        bodies: &[BodyDef],
        seen: &mut HashSet<String>,
    ) -> R<FarFieldDef> {
        let RawObserver::FarField {
            name,
            axis,
            phi_zero,
            theta_step_deg,
            phi_step_deg,
            analysers_deg,
            face,
            spot,
            conoscope,
        } = o
        else {
            return self.err(path, "internal: not a far field");
        };
        self.unique_observer(seen, path, name)?;
        // A face's far field looks along its outward normal.
        let face = match face {
            Some(f) => {
                let fpath = format!("{path}.face");
                let r = self.face_ref(&fpath, f, bodies)?;
                let Shape::Box(bx) = &bodies[r.body].shape else {
                    return self.err(fpath, "needs a box face (its area and normal)");
                };
                let bf = BoxFace::ALL[r.local];
                let size = bx.max - bx.min;
                let area = (0..3)
                    .filter(|&a| a != r.local / 2)
                    .map(|a| size[a])
                    .product();
                Some((r, bf.normal(), area, bx.face_frame(r.local)))
            }
            None => None,
        };
        // A spot: a disc wholly on the face.
        let spot = match (spot, &face) {
            (None, _) => None,
            (Some(_), None) => {
                return self.err(format!("{path}.spot"), "a spot lies on a face: give `face`");
            }
            (Some(sp), Some((_, _, _, (origin, u, v)))) => {
                let sp_path = format!("{path}.spot");
                let radius = self.positive(&format!("{sp_path}.radius_mm"), sp.radius_mm)?;
                let [a, b] = sp.uv;
                let (w, h) = (u.length(), v.length());
                let (a, b) = (
                    self.finite(&format!("{sp_path}.uv[0]"), a)?,
                    self.finite(&format!("{sp_path}.uv[1]"), b)?,
                );
                if !(a * w >= radius - 1e-9
                    && (1.0 - a) * w >= radius - 1e-9
                    && b * h >= radius - 1e-9
                    && (1.0 - b) * h >= radius - 1e-9)
                {
                    return self.err(
                        sp_path,
                        format!(
                            "the disc of {radius} mm at ({a}, {b}) of the {w} × {h} mm face must lie on it"
                        ),
                    );
                }
                Some((*origin + a * *u + b * *v, radius))
            }
        };
        let face = face.map(|(r, n, area, _)| {
            let area = spot.map_or(area, |(_, rad)| std::f64::consts::PI * rad * rad);
            (r, n, area)
        });
        let (axis, phi_zero) =
            self.far_field_frame(path, *axis, *phi_zero, face.map_or(default_axis, |f| f.1))?;
        if let Some((_, normal, _)) = face {
            if axis.dot(normal) < 1.0 - 1e-9 {
                return self.err(
                    format!("{path}.axis"),
                    "a far field of one face looks along its outward normal: leave axis out",
                );
            }
        }
        let theta_step_deg = self.angle_step(
            &format!("{path}.theta_step_deg"),
            *theta_step_deg,
            5.0,
            180.0,
        )?;
        let phi_step_deg =
            self.angle_step(&format!("{path}.phi_step_deg"), *phi_step_deg, 15.0, 360.0)?;
        if face.is_some() && (90.0 / phi_step_deg - (90.0 / phi_step_deg).round()).abs() > 1e-9 {
            return self.err(
                format!("{path}.phi_step_deg"),
                "must divide 90° for a face's viewing-angle planes (φ = 0, 90, 180, 270°)",
            );
        }
        let mut analysers = Vec::new();
        for (k, &a) in analysers_deg.iter().enumerate() {
            let a = self.finite(&format!("{path}.analysers_deg[{k}]"), a)?;
            let r = a.to_radians();
            analysers.push((a, r.cos() * phi_zero + r.sin() * axis.cross(phi_zero)));
        }
        if analysers.len() > 16 {
            return self.err(format!("{path}.analysers_deg"), "at most 16 analysers");
        }
        if *conoscope && face.is_none() {
            return self.err(
                format!("{path}.conoscope"),
                "a conoscope is a face's luminance over angle: give `face`",
            );
        }
        Ok(FarFieldDef {
            name: name.clone(),
            axis,
            phi_zero,
            theta_step_deg,
            phi_step_deg,
            analysers,
            face: face.map(|(r, _, area)| (r, area)),
            spot,
            conoscope: *conoscope,
        })
    }

    /// A camera's position, look-at distance and (forward, right, up) frame.
    fn camera_frame(
        &self,
        path: &str,
        position: Vec3,
        look_at: Vec3,
        up: Option<Vec3>,
    ) -> R<(DVec3, f64, [DVec3; 3])> {
        let position = self.vec3(&format!("{path}.position"), position)?;
        let target = self.vec3(&format!("{path}.look_at"), look_at)?;
        let dist = (target - position).length();
        if !(dist > 0.0) {
            return self.err(format!("{path}.look_at"), "must differ from position");
        }
        let forward = (target - position) / dist;
        let up = match up {
            Some(u) => self.unit(&format!("{path}.up"), u)?,
            None if forward.z.abs() < 0.9 => DVec3::Z,
            None => DVec3::Y,
        };
        let right = forward.cross(up);
        if right.length() < 1e-6 {
            return self.err(
                format!("{path}.up"),
                "must not be parallel to the viewing direction",
            );
        }
        let right = right.normalize();
        Ok((position, dist, [forward, right, right.cross(forward)]))
    }

    /// tan of half the vertical field of view, and the pixel grid.
    fn camera_grid(&self, path: &str, fov_deg: f64, resolution: [u32; 2]) -> R<(f64, [usize; 2])> {
        if !(fov_deg.is_finite() && fov_deg > 0.1 && fov_deg < 170.0) {
            return self.err(format!("{path}.fov_deg"), "must lie in (0.1, 170) degrees");
        }
        let res = [resolution[0] as usize, resolution[1] as usize];
        if res[0] == 0 || res[1] == 0 || res[0] * res[1] > 4_000_000 {
            return self.err(format!("{path}.resolution"), "need 1..4e6 pixels in all");
        }
        Ok(((0.5 * fov_deg.to_radians()).tan(), res))
    }

    /// A luminance map's box face: its reference, (origin, u, v, outward
    /// normal) and the viewing direction, which must look at it from outside.
    fn map_face(
        &self,
        path: &str,
        face: &str,
        view: Option<Vec3>,
        bodies: &[BodyDef],
    ) -> R<(FaceRef, [DVec3; 5])> {
        let f = self.face_ref(&format!("{path}.face"), face, bodies)?;
        let Shape::Box(bx) = &bodies[f.body].shape else {
            return self.err(format!("{path}.face"), "luminance maps are of box faces");
        };
        let normal = BoxFace::ALL[f.local].normal();
        let (origin, u, v) = bx.face_frame(f.local);
        let view = match view {
            Some(w) => self.unit(&format!("{path}.view"), w)?,
            None => normal,
        };
        if view.dot(normal) < 0.05 {
            return self.err(
                format!("{path}.view"),
                "must look at the face from outside, less than ~87° from its normal",
            );
        }
        Ok((f, [origin, u, v, normal, view]))
    }

    /// The forward-only cross-check cone's half-angle (default 10°; the
    /// estimate itself when the estimator is `forward`).
    fn forward_cone(&self, path: &str, deg: Option<f64>, estimator: EstimatorChoice) -> R<f64> {
        let deg = deg.unwrap_or(10.0);
        if !(deg.is_finite() && (0.0..=60.0).contains(&deg)) {
            return self.err(
                format!("{path}.forward_cone_deg"),
                "must lie in 0..60 degrees",
            );
        }
        if estimator == EstimatorChoice::Forward && deg == 0.0 {
            return self.err(
                format!("{path}.forward_cone_deg"),
                "must be > 0 with estimator \"forward\" (the cone is the estimate)",
            );
        }
        Ok(deg)
    }

    /// A far field's axis and φ = 0 direction (made ⊥ the axis).
    fn far_field_frame(
        &self,
        path: &str,
        axis: Option<Vec3>,
        phi_zero: Option<Vec3>,
        default_axis: DVec3,
    ) -> R<(DVec3, DVec3)> {
        let axis = match axis {
            Some(a) => self.unit(&format!("{path}.axis"), a)?,
            None => default_axis,
        };
        let phi_zero = match phi_zero {
            Some(p) => {
                let p = self.unit(&format!("{path}.phi_zero"), p)?;
                let q = p - p.dot(axis) * axis;
                if q.length() < 1e-6 {
                    return self.err(
                        format!("{path}.phi_zero"),
                        "must not be parallel to the axis",
                    );
                }
                q.normalize()
            }
            None => {
                let r = if axis.x.abs() < 0.9 {
                    DVec3::X
                } else {
                    DVec3::Y
                };
                (r - r.dot(axis) * axis).normalize()
            }
        };
        Ok((axis, phi_zero))
    }

    /// A bin step in degrees within 0.5..90 that divides `span` evenly.
    fn angle_step(&self, p: &str, v: Option<f64>, default: f64, span: f64) -> R<f64> {
        let v = v.unwrap_or(default);
        let k = span / v;
        if !(v.is_finite() && (0.5..=90.0).contains(&v)) || (k - k.round()).abs() > 1e-9 {
            return self.err(
                p,
                format!("must be within 0.5..90 and divide {span} evenly, got {v}"),
            );
        }
        Ok(v)
    }
}

/// The observers of a device file, by kind.
pub(super) struct Observers {
    pub far_fields: Vec<FarFieldDef>,
    pub luminance_maps: Vec<LuminanceMapDef>,
    pub cameras: Vec<CameraDef>,
    pub illuminance_maps: Vec<IlluminanceMapDef>,
}

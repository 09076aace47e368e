//! The scene built from a validated device: bodies with their regions
//! (interior, parent), global face ids, and where each source starts.
//!
//! Regions: region 0 is the ambient; region b+1 is the interior of body b.
//! Bodies may nest (a body inside another) but not partially overlap.
//! Touching bodies are separated by an infinitesimal ambient gap (no optical
//! contact), which is what an air gap or a reflector sheet laid on a guide is.

use std::sync::Arc;

use glam::DVec3;

use crate::device::{BodyDef, Device, DeviceError, Shape};
use crate::geometry::{AaBox, Mesh};
use crate::media::Medium;
use crate::media::medium::MediumAt;
use crate::optics::{Finish, IndexModel};
use crate::sources::{Emitter, Source};

pub const AMBIENT: u32 = 0;

#[derive(Debug)]
pub enum BodyShape {
    Box(AaBox),
    Mesh(Arc<Mesh>),
}

#[derive(Debug)]
pub struct Body {
    pub name: String,
    pub shape: BodyShape,
    /// Region of the interior (body index + 1).
    pub region: u32,
    /// Region on the outside of its surface.
    pub parent: u32,
    /// Global id of its first face (box: 6 faces, mesh: 1).
    pub face_base: u32,
}

#[derive(Debug)]
pub struct Region {
    pub index: Option<IndexModel>,
    pub medium: Option<usize>,
    /// The body whose interior this is (None for the ambient).
    pub body: Option<u32>,
    /// Bodies directly inside this region.
    pub children: Vec<u32>,
}

#[derive(Debug)]
pub struct Face {
    pub name: String,
    pub body: u32,
    pub finish: Finish,
}

#[derive(Debug)]
pub struct SceneSource {
    pub source: Source,
    /// Start region of each copy.
    pub regions: Vec<u32>,
}

#[derive(Debug)]
pub struct Scene {
    pub bodies: Vec<Body>,
    pub regions: Vec<Region>,
    pub faces: Vec<Face>,
    pub media: Vec<Medium>,
    pub sources: Vec<SceneSource>,
    pub total_power_w: f64,
    /// Printed-dot coverage patterns (`Finish::Dots` indexes them).
    pub patterns: Vec<crate::optics::CoveragePattern>,
}

/// The ray's optical surroundings at its wavelength, cached until it changes region.
#[derive(Clone, Copy, Debug)]
pub struct RegionAt {
    pub n: f64,
    pub medium: Option<(usize, MediumAt)>,
}

#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f64,
    pub body: u32,
    /// Box face 0..6, or 0 for a mesh.
    pub local_face: u32,
    /// Mesh triangle (u32::MAX for a box).
    pub prim: u32,
    /// Unit normal (outward for a box; geometric for a mesh).
    pub normal: DVec3,
    /// True when the ray leaves the body's interior.
    pub exiting: bool,
}

/// What the next intersection query must ignore: the whole of a convex body
/// just left (prim = MAX), or the one mesh triangle the ray starts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Skip {
    pub body: u32,
    pub prim: u32,
}

impl Skip {
    pub const NONE: Skip = Skip {
        body: u32::MAX,
        prim: u32::MAX,
    };

    /// What to skip after an interaction at `hit`: the triangle on a mesh;
    /// on a box, nothing when the ray is inside it afterwards (its exit picks
    /// planes by direction) and the whole convex box when it is outside.
    #[inline]
    pub fn after(hit: &Hit, is_mesh: bool, inside_after: bool) -> Skip {
        if is_mesh {
            Skip {
                body: hit.body,
                prim: hit.prim,
            }
        } else if inside_after {
            Skip::NONE
        } else {
            Skip {
                body: hit.body,
                prim: u32::MAX,
            }
        }
    }
}

fn shape_volume(s: &BodyShape) -> f64 {
    match s {
        BodyShape::Box(b) => b.volume(),
        BodyShape::Mesh(m) => m.volume(),
    }
}

fn shape_contains_point(s: &BodyShape, p: DVec3) -> bool {
    match s {
        BodyShape::Box(b) => b.contains(p),
        BodyShape::Mesh(m) => m.contains(p),
    }
}

fn shape_points(s: &BodyShape) -> Vec<DVec3> {
    match s {
        BodyShape::Box(b) => (0..8)
            .map(|k| {
                DVec3::new(
                    if k & 1 == 0 { b.min.x } else { b.max.x },
                    if k & 2 == 0 { b.min.y } else { b.max.y },
                    if k & 4 == 0 { b.min.z } else { b.max.z },
                )
            })
            .collect(),
        BodyShape::Mesh(m) => m.vertices().collect(),
    }
}

fn bounds(s: &BodyShape) -> AaBox {
    match s {
        BodyShape::Box(b) => *b,
        BodyShape::Mesh(m) => AaBox {
            min: m.min,
            max: m.max,
        },
    }
}

/// Does `outer` contain all of `inner`?
fn contains_body(outer: &BodyShape, inner: &BodyShape) -> bool {
    match (outer, inner) {
        (BodyShape::Box(a), _) => a.contains_box(&bounds(inner)),
        (BodyShape::Mesh(m), _) => {
            bounds(outer).contains_box(&bounds(inner))
                && shape_points(inner).iter().all(|&p| m.contains(p))
        }
    }
}

/// Do the two solids share interior volume without one containing the other?
fn partially_overlap(a: &BodyShape, b: &BodyShape) -> bool {
    if !bounds(a).overlaps(&bounds(b)) {
        return false;
    }
    match (a, b) {
        (BodyShape::Box(_), BodyShape::Box(_)) => true,
        _ => {
            let strictly_inside = |s: &BodyShape, p: DVec3| {
                let bb = bounds(s);
                p.cmpgt(bb.min).all() && p.cmplt(bb.max).all() && shape_contains_point(s, p)
            };
            shape_points(a).iter().any(|&p| strictly_inside(b, p))
                || shape_points(b).iter().any(|&p| strictly_inside(a, p))
        }
    }
}

/// Where the segment p→q (length > 0) crosses the surface of `b` strictly
/// between its ends (margin `eps` at each end)?
fn segment_crosses(b: &BodyShape, p: DVec3, q: DVec3, eps: f64) -> bool {
    let len = (q - p).length();
    if len <= 2.0 * eps {
        return false;
    }
    let d = (q - p) / len;
    match b {
        BodyShape::Mesh(m) => m
            .intersect(p, d, len - eps, None)
            .is_some_and(|h| h.t > eps),
        BodyShape::Box(bx) => {
            // The line's interval inside the box (slabs); a crossing is an end of it within the segment.
            let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
            for a in 0..3 {
                if d[a] == 0.0 {
                    if p[a] < bx.min[a] || p[a] > bx.max[a] {
                        return false;
                    }
                    continue;
                }
                let (u, v) = ((bx.min[a] - p[a]) / d[a], (bx.max[a] - p[a]) / d[a]);
                t0 = t0.max(u.min(v));
                t1 = t1.min(u.max(v));
            }
            t0 <= t1 && [t0, t1].iter().any(|&t| t > eps && t < len - eps)
        }
    }
}

/// The edges of a body's surface (a box's twelve, a mesh's triangles').
fn shape_edges(s: &BodyShape) -> Vec<(DVec3, DVec3)> {
    match s {
        BodyShape::Box(_) => {
            let c = shape_points(s);
            let mut out = Vec::new();
            for i in 0..8usize {
                for bit in [1usize, 2, 4] {
                    if i & bit == 0 {
                        out.push((c[i], c[i | bit]));
                    }
                }
            }
            out
        }
        BodyShape::Mesh(m) => m.edges().collect(),
    }
}

/// Distance from p to the surface of `b` is below `tol`.
fn on_surface(b: &BodyShape, p: DVec3, tol: f64) -> bool {
    match b {
        BodyShape::Mesh(m) => m.any_within(p, tol),
        BodyShape::Box(bx) => {
            if bx.contains(p) {
                (p - bx.min).min(bx.max - p).min_element() < tol
            } else {
                bx.distance(p) < tol
            }
        }
    }
}

/// How two bodies of which one is a mesh may not meet: their surfaces cross
/// (neither inside the other nor apart), or they touch or coincide (a
/// shared wall: rays leak between the two meshes' rounding).
fn mesh_contact(a: &BodyShape, b: &BodyShape) -> Option<&'static str> {
    let (ba, bb) = (bounds(a), bounds(b));
    let scale = (ba.max - ba.min)
        .max_element()
        .max((bb.max - bb.min).max_element());
    let tol = 1e-7 * scale;
    let grown = AaBox {
        min: bb.min - DVec3::splat(tol),
        max: bb.max + DVec3::splat(tol),
    };
    if !ba.overlaps(&grown) {
        return None;
    }
    let eps = 1e-9 * scale;
    let crosses = |x: &BodyShape, y: &BodyShape| {
        shape_edges(x)
            .iter()
            .any(|&(p, q)| segment_crosses(y, p, q, eps))
    };
    if crosses(a, b) || crosses(b, a) {
        return Some("its surface crosses");
    }
    let touches =
        |x: &BodyShape, y: &BodyShape| shape_points(x).iter().any(|&p| on_surface(y, p, tol));
    if touches(a, b) || touches(b, a) {
        return Some("it touches or coincides with");
    }
    None
}

/// Positions are f64: 1e15 mm from the origin one ulp is 0.125 mm, and a
/// 4 mm slab or a 0.1 mm air gap there is no longer geometry. The smallest
/// dimension (a box's size, a mesh's extent, an emitter's size) must span at
/// least 1e-9 of the largest coordinate (≈ 4.5e6 ulps), the scale the hit
/// tolerances assume. The error names the smallest one.
fn check_resolution(device: &Device) -> Result<(), (String, String)> {
    let mut far: f64 = 0.0;
    let mut smallest: Option<(String, f64)> = None;
    let mut feature = |path: String, v: f64| {
        if v > 0.0 && smallest.as_ref().is_none_or(|(_, s)| v < *s) {
            smallest = Some((path, v));
        }
    };
    for (i, b) in device.bodies.iter().enumerate() {
        let (lo, hi, path) = match &b.shape {
            Shape::Box(a) => (a.min, a.max, format!("bodies[{i}].shape.size")),
            Shape::Mesh { mesh, .. } => (mesh.min, mesh.max, format!("bodies[{i}].shape")),
        };
        far = far.max(lo.abs().max_element()).max(hi.abs().max_element());
        feature(path, (hi - lo).min_element());
    }
    for (i, s) in device.sources.iter().enumerate() {
        for c in &s.centers {
            far = far.max(c.abs().max_element());
        }
        match &s.emitter {
            Emitter::Led { size, .. } => {
                feature(format!("sources[{i}].size"), size[0].min(size[1]))
            }
            Emitter::Beam { radius, .. } => feature(format!("sources[{i}].radius"), *radius),
        }
    }
    match smallest {
        Some((path, g)) if g < 1e-9 * far => Err((
            path,
            format!(
                "the smallest dimension, {g:e} mm, is below what positions resolve {far:e} mm from the origin (one step of f64 there is {:e} mm); move the device near the origin",
                far * f64::EPSILON
            ),
        )),
        _ => Ok(()),
    }
}

/// A place in the device file and what is wrong there.
type Refusal = (String, String);

/// The bodies (each its own region, parent still the ambient) and their faces.
fn bodies_and_faces(device: &Device) -> (Vec<Body>, Vec<Face>) {
    let mut bodies = Vec::new();
    let mut faces = Vec::new();
    for (i, b) in device.bodies.iter().enumerate() {
        let BodyDef {
            name,
            shape,
            finishes,
            ..
        } = b;
        let shape = match shape {
            Shape::Box(bx) => BodyShape::Box(*bx),
            Shape::Mesh { mesh, .. } => BodyShape::Mesh(mesh.clone()),
        };
        let face_base = faces.len() as u32;
        for (k, f) in finishes.iter().enumerate() {
            faces.push(Face {
                name: b.face_name(k),
                body: i as u32,
                finish: *f,
            });
        }
        bodies.push(Body {
            name: name.clone(),
            shape,
            region: i as u32 + 1,
            parent: AMBIENT,
            face_base,
        });
    }
    (bodies, faces)
}

/// A mesh must lie wholly inside or wholly apart from every other body.
fn check_mesh_contacts(bodies: &[Body]) -> Result<(), Refusal> {
    let n = bodies.len();
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (&bodies[i].shape, &bodies[j].shape);
            if !matches!(a, BodyShape::Mesh(_)) && !matches!(b, BodyShape::Mesh(_)) {
                continue;
            }
            if let Some(how) = mesh_contact(a, b) {
                return Err((
                    format!("bodies[{j}]"),
                    format!(
                        "{how} bodies[{i}] ({:?}); a mesh body must lie wholly inside another body, or apart from it, with a gap",
                        bodies[i].name
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Nesting: each body's parent is the smallest body that contains all of it;
/// bodies that coincide or partly overlap are refused.
fn nest(bodies: &mut [Body]) -> Result<(), Refusal> {
    let n = bodies.len();
    for i in 0..n {
        let mut parent: Option<(usize, f64)> = None;
        for j in 0..n {
            if i == j {
                continue;
            }
            let (a, b) = (&bodies[j].shape, &bodies[i].shape);
            if contains_body(a, b) {
                if contains_body(b, a) {
                    return Err((
                        format!("bodies[{i}]"),
                        format!("coincides with bodies[{j}] ({:?})", bodies[j].name),
                    ));
                }
                let v = shape_volume(a);
                if parent.is_none_or(|(_, pv)| v < pv) {
                    parent = Some((j, v));
                }
            } else if !contains_body(b, a) && partially_overlap(a, b) {
                return Err((
                    format!("bodies[{i}]"),
                    format!(
                        "overlaps bodies[{j}] ({:?}); bodies may nest or touch but not intersect",
                        bodies[j].name
                    ),
                ));
            }
        }
        bodies[i].parent = parent.map_or(AMBIENT, |(j, _)| j as u32 + 1);
    }
    Ok(())
}

/// The ambient and each body's interior, with their children; a child
/// inside an opaque body can never be reached and is refused.
fn regions(device: &Device, bodies: &[Body]) -> Result<Vec<Region>, Refusal> {
    let mut regions = vec![Region {
        index: Some(device.ambient.clone()),
        medium: None,
        body: None,
        children: Vec::new(),
    }];
    for (i, b) in device.bodies.iter().enumerate() {
        regions.push(Region {
            index: b.index.clone(),
            medium: b.medium,
            body: Some(i as u32),
            children: Vec::new(),
        });
    }
    for (i, b) in bodies.iter().enumerate() {
        regions[b.parent as usize].children.push(i as u32);
    }
    for (i, b) in bodies.iter().enumerate() {
        if b.parent != AMBIENT && regions[b.parent as usize].index.is_none() {
            return Err((
                format!("bodies[{i}]"),
                "lies inside an opaque body (no fresnel face), where no light can reach it".into(),
            ));
        }
    }
    Ok(regions)
}

impl Scene {
    pub fn build(device: &Device, file: &str) -> Result<Scene, DeviceError> {
        let err = |(location, message): Refusal| DeviceError {
            file: file.to_string(),
            location,
            message,
        };
        check_resolution(device).map_err(err)?;
        let (mut bodies, faces) = bodies_and_faces(device);
        check_mesh_contacts(&bodies).map_err(err)?;
        nest(&mut bodies).map_err(err)?;
        let regions = regions(device, &bodies).map_err(err)?;
        let mut scene = Scene {
            bodies,
            regions,
            faces,
            media: device.media.clone(),
            sources: Vec::new(),
            total_power_w: 0.0,
            patterns: device.patterns.clone(),
        };
        for (si, s) in device.sources.iter().enumerate() {
            let regions = scene.source_regions(si, s).map_err(err)?;
            scene.total_power_w += s.total_power_w();
            scene.sources.push(SceneSource {
                source: s.clone(),
                regions,
            });
        }
        scene.check_column_maps(device).map_err(err)?;
        Ok(scene)
    }

    /// Why the column estimator (tally/scorers/column.rs), which joins
    /// collisions to a map along specular chains inside one box, cannot see
    /// all the light of a map of body `b` seen along `view` (outward face
    /// normal `normal`); None: it can. Only light scattered inside the box
    /// is in it, so: a box with a medium, the only body, in a clear ambient,
    /// no diffuse face, no source inside, and no source in front of a face
    /// through which its unscattered light could refract onto a chain
    /// direction (|u·n_F| ≥ cos θ_c for a face F the source faces, u the
    /// inner view direction at 555 nm, with a 0.01 margin for dispersion).
    pub fn column_unfit(&self, b: usize, view: DVec3, normal: DVec3) -> Option<String> {
        let body = &self.bodies[b];
        let region = &self.regions[body.region as usize];
        let BodyShape::Box(bx) = &body.shape else {
            return Some("needs a box body".to_string());
        };
        if let Some(other) = self.bodies.iter().find(|o| o.name != body.name) {
            return Some(format!(
                "sees light scattered inside one box only, and body {:?} could send light into {:?}",
                other.name, body.name
            ));
        }
        if self.regions[body.parent as usize].medium.is_some() {
            return Some(format!(
                "sees light scattered inside {:?} only, and the medium around it scatters too",
                body.name
            ));
        }
        if region.medium.is_none() {
            return Some(format!("needs a medium in body {:?}", body.name));
        }
        if let Some(&c) = region.children.first() {
            return Some(format!(
                "needs body {:?} to hold no other body (it holds {:?})",
                body.name, self.bodies[c as usize].name
            ));
        }
        if let Some(f) = (0..6)
            .map(|k| &self.faces[(body.face_base + k) as usize])
            .find(|f| matches!(f.finish, Finish::Lambertian { .. } | Finish::Dots { .. }))
        {
            return Some(format!(
                "sees specular chains only, and face {:?} is diffuse; use \"point\" or \"beam\"",
                f.name
            ));
        }
        if let Some(s) = self
            .sources
            .iter()
            .find(|s| s.regions.contains(&body.region))
        {
            return Some(format!(
                "sees scattered light only, and source {:?} shines inside body {:?}",
                s.source.name, body.name
            ));
        }
        let lambda = crate::spectral::LAMBDA_REF;
        let (n_in, n_out) = (
            self.index_at(body.region, lambda),
            self.index_at(body.parent, lambda),
        );
        let Some(u) = crate::optics::fresnel::inner_view(view, normal, n_in, n_out) else {
            return Some("sees no light leaving toward this view".to_string());
        };
        let cos_c = (1.0 - (n_out / n_in).powi(2).min(1.0)).sqrt();
        for s in &self.sources {
            for &c in &s.source.centers {
                for face in crate::geometry::aabox::BoxFace::ALL {
                    let nf = face.normal();
                    let on_plane = if nf.max_element() > 0.0 {
                        bx.max
                    } else {
                        bx.min
                    };
                    let in_front = (c - on_plane).dot(nf) > 0.0;
                    if in_front && u.dot(nf).abs() + 0.01 >= cos_c {
                        return Some(format!(
                            "sees scattered light only, and source {:?} faces {}.{}, through which its unscattered light could leave toward the observer",
                            s.source.name,
                            body.name,
                            face.name()
                        ));
                    }
                }
            }
        }
        None
    }

    /// Refuse a map that asks for the column estimator where it cannot see.
    fn check_column_maps(&self, device: &Device) -> Result<(), Refusal> {
        for def in &device.luminance_maps {
            if def.estimator != crate::device::EstimatorChoice::Column {
                continue;
            }
            if let Some(why) = self.column_unfit(def.face.body, def.view, def.normal) {
                return Err((
                    format!("{}.estimator", def.path),
                    format!("\"column\" {why}"),
                ));
            }
        }
        Ok(())
    }

    /// The region each copy of source `si` emits into: its whole emitting
    /// area in one region, and not inside an opaque body.
    fn source_regions(&self, si: usize, s: &Source) -> Result<Vec<u32>, Refusal> {
        let mut regs = Vec::new();
        for (k, &c) in s.centers.iter().enumerate() {
            let r = self.region_of_point(c);
            // Every corner of the emitting area must be in the same region.
            let corners: Vec<DVec3> = match &s.emitter {
                Emitter::Led { frame, size, .. } => {
                    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                        .iter()
                        .map(|(a, b)| {
                            c + frame.s * (0.5 * a * size[0]) + frame.t * (0.5 * b * size[1])
                        })
                        .collect()
                }
                Emitter::Beam { frame, radius } => vec![
                    c + frame.s * *radius,
                    c - frame.s * *radius,
                    c + frame.t * *radius,
                    c - frame.t * *radius,
                ],
            };
            if corners.iter().any(|&p| self.region_of_point(p) != r) {
                return Err((
                    format!("sources[{si}]"),
                    format!(
                        "the emitting area of copy {k} crosses a body surface; place it wholly in one region (e.g. behind a 0.1 mm air gap)"
                    ),
                ));
            }
            if r != AMBIENT && self.regions[r as usize].index.is_none() {
                return Err((
                    format!("sources[{si}]"),
                    format!("copy {k} sits inside an opaque body"),
                ));
            }
            regs.push(r);
        }
        Ok(regs)
    }

    /// Innermost region containing p (load time only). A point exactly on a
    /// surface counts as inside that body.
    pub fn region_of_point(&self, p: DVec3) -> u32 {
        let mut best: Option<(u32, f64)> = None;
        for b in &self.bodies {
            if shape_contains_point(&b.shape, p) {
                let v = shape_volume(&b.shape);
                if best.is_none_or(|(_, bv)| v < bv) {
                    best = Some((b.region, v));
                }
            }
        }
        best.map_or(AMBIENT, |(r, _)| r)
    }

    pub fn has_media(&self) -> bool {
        self.regions.iter().any(|r| r.medium.is_some())
    }

    pub fn has_meshes(&self) -> bool {
        self.bodies
            .iter()
            .any(|b| matches!(b.shape, BodyShape::Mesh(_)))
    }

    /// The refractive index of a region at λ (1 where it has none).
    #[inline]
    pub fn index_at(&self, region: u32, lambda_nm: f64) -> f64 {
        self.regions[region as usize]
            .index
            .as_ref()
            .map_or(1.0, |m| m.n(lambda_nm))
    }

    pub fn region_at(&self, region: u32, lambda_nm: f64) -> RegionAt {
        let r = &self.regions[region as usize];
        RegionAt {
            n: self.index_at(region, lambda_nm),
            medium: r.medium.map(|k| (k, self.media[k].at(lambda_nm))),
        }
    }

    #[inline]
    fn body_hit(
        &self,
        bi: u32,
        o: DVec3,
        d: DVec3,
        exiting: bool,
        skip: Skip,
        t_max: f64,
    ) -> Option<Hit> {
        let body = &self.bodies[bi as usize];
        match &body.shape {
            BodyShape::Box(b) => {
                if exiting {
                    let (t, f) = b.exit(o, d);
                    Some(Hit {
                        t,
                        body: bi,
                        local_face: f as u32,
                        prim: u32::MAX,
                        normal: f.normal(),
                        exiting,
                    })
                } else {
                    if skip.body == bi {
                        return None;
                    }
                    let (t, f) = b.entry(o, d)?;
                    (t < t_max).then_some(Hit {
                        t,
                        body: bi,
                        local_face: f as u32,
                        prim: u32::MAX,
                        normal: f.normal(),
                        exiting,
                    })
                }
            }
            BodyShape::Mesh(m) => {
                let sp = if skip.body == bi {
                    Some(skip.prim)
                } else {
                    None
                };
                let h = m.intersect(o, d, t_max, sp)?;
                Some(Hit {
                    t: h.t,
                    body: bi,
                    local_face: 0,
                    prim: h.prim,
                    normal: h.normal,
                    exiting,
                })
            }
        }
    }

    /// Nearest surface along o + t d from inside `region`: its own body's
    /// boundary (leaving) or a child body's (entering).
    #[inline]
    pub fn intersect(&self, region: u32, o: DVec3, d: DVec3, skip: Skip) -> Option<Hit> {
        let r = &self.regions[region as usize];
        let mut best: Option<Hit> = None;
        if let Some(b) = r.body {
            best = self.body_hit(b, o, d, true, skip, f64::INFINITY);
        }
        for &c in &r.children {
            let t_max = best.map_or(f64::INFINITY, |h| h.t);
            if let Some(h) = self.body_hit(c, o, d, false, skip, t_max) {
                if h.t < t_max {
                    best = Some(h);
                }
            }
        }
        best
    }
}

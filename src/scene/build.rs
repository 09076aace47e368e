//! Building the scene from a validated device: meshes read, media
//! computed, bodies nested into regions, sources placed.

use glam::DVec3;

use super::shapes::{contains_body, mesh_contact, partially_overlap, shape_volume};
use super::{AMBIENT, Body, BodyShape, Face, Region, Scene, SceneSource, media, meshes};
use crate::device::{BodyDef, Device, DeviceError, Shape};
use crate::geometry::BoxFace;
use crate::optics::Finish;
use crate::optics::film::FilmStack;
use crate::sources::{Emitter, Source};
use crate::spectral::LAMBDA_REF;
use crate::spectral::nodes::WavelengthNodes;

/// The wavelengths the sources emit, [min, max] nm.
fn spectral_range(sources: &[Source]) -> (f64, f64) {
    let (lo, hi) = sources.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), s| {
        let (a, b) = s.spectrum.range();
        (lo.min(a), hi.max(b))
    });
    if lo <= hi {
        (lo, hi)
    } else {
        (LAMBDA_REF, LAMBDA_REF)
    }
}

/// Positions are f64: 1e15 mm from the origin one ulp is 0.125 mm, and a
/// 4 mm slab or a 0.1 mm air gap there is no longer geometry. The smallest
/// dimension (a box's size, a mesh's extent, an emitter's size) must span at
/// least 1e-9 of the largest coordinate (≈ 4.5e6 ulps), the scale the hit
/// tolerances assume. The error names the smallest one.
fn check_resolution(device: &Device, bodies: &[Body]) -> Result<(), Refusal> {
    let mut far: f64 = 0.0;
    let mut smallest: Option<(String, f64)> = None;
    let mut feature = |path: String, v: f64| {
        if v > 0.0 && smallest.as_ref().is_none_or(|(_, s)| v < *s) {
            smallest = Some((path, v));
        }
    };
    for (i, b) in bodies.iter().enumerate() {
        let (lo, hi, path) = match &b.shape {
            BodyShape::Box(a) => (a.min, a.max, format!("bodies[{i}].shape.size")),
            BodyShape::Mesh(mesh) => (mesh.min, mesh.max, format!("bodies[{i}].shape")),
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
            // A ray file's start points span its emitter; a point source spans nothing.
            Emitter::RayFile { rays, .. } => {
                let [lo, hi] = rays.bbox;
                let spans = (0..3).map(|k| hi[k] - lo[k]).filter(|&d| d > 0.0);
                feature(
                    format!("sources[{i}].file"),
                    spans.fold(f64::INFINITY, f64::min),
                )
            }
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
pub(super) type Refusal = (String, String);

/// The bodies (each its own region, parent still the ambient, meshes read)
/// and their faces.
fn bodies_and_faces(device: &Device) -> Result<(Vec<Body>, Vec<Face>, Vec<FilmStack>), Refusal> {
    let mut bodies = Vec::new();
    let mut faces = Vec::new();
    let mut stacks = Vec::new();
    for (i, b) in device.bodies.iter().enumerate() {
        let BodyDef {
            name,
            shape,
            finishes,
            ..
        } = b;
        let shape = match shape {
            Shape::Box(bx) => BodyShape::Box(*bx),
            Shape::Mesh(spec) => BodyShape::Mesh(
                meshes::load(spec).map_err(|e| (format!("bodies[{i}].shape.file"), e))?,
            ),
        };
        let face_base = faces.len() as u32;
        for (k, f) in finishes.iter().enumerate() {
            faces.push(Face {
                name: b.face_name(k),
                body: i as u32,
                finish: *f,
            });
        }
        if let BodyShape::Box(bx) = &shape {
            for ff in &b.films {
                let (_, u, v) = bx.face_frame(ff.face);
                let face = face_base + ff.face as u32;
                faces[face as usize].finish = Finish::Filmed {
                    stack: stacks.len() as u32,
                };
                stacks.push(FilmStack::new(
                    b.face_name(ff.face),
                    ff.films.clone(),
                    BoxFace::ALL[ff.face].normal(),
                    u.normalize(),
                    v.normalize(),
                ));
            }
        }
        bodies.push(Body {
            name: name.clone(),
            shape,
            region: i as u32 + 1,
            parent: AMBIENT,
            face_base,
        });
    }
    Ok((bodies, faces, stacks))
}

/// A stack's gaps are the ambient: its face must lie on a body in the ambient.
fn check_stacks(device: &Device, bodies: &[Body]) -> Result<(), Refusal> {
    for (i, (d, b)) in device.bodies.iter().zip(bodies).enumerate() {
        if !d.films.is_empty() && b.parent != AMBIENT {
            return Err((
                format!("bodies[{i}].films"),
                "film stacks lie over faces that border the ambient (their gaps are the ambient); this body is inside another body".into(),
            ));
        }
    }
    Ok(())
}

impl Scene {
    /// The backward pass crosses film stacks (transport/films.rs) with the
    /// sheets' coefficients at λ_ref: refuse the observers that would see
    /// through a polarizer whose coefficients vary with λ, and illuminance
    /// maps on a face under a stack (the arrivals there are under it).
    fn check_film_observers(&self, device: &Device) -> Result<(), Refusal> {
        let spectral = self.stacks.iter().find_map(|st| {
            st.films
                .iter()
                .position(|f| f.polarizer().is_some_and(|p| p.spectral()))
                .map(|k| (st, k))
        });
        let mut backward = device
            .luminance_maps
            .iter()
            .map(|m| m.path.clone())
            .chain(device.cameras.iter().map(|c| c.path.clone()));
        if let (Some((st, k)), Some(path)) = (spectral, backward.next()) {
            return Err((
                path,
                format!(
                    "luminance maps and cameras are traced backward with each polarizer's coefficients at one wavelength, and film {k} over {} has tabulated ones; give it constant coefficients, or use the far field's viewing-angle luminance",
                    st.face_name
                ),
            ));
        }
        for m in &device.illuminance_maps {
            if let Some(f) = m.face {
                let id = self.face_id(f);
                if matches!(self.faces[id as usize].finish, Finish::Filmed { .. }) {
                    return Err((
                        m.path.clone(),
                        format!(
                            "{} lies under a film stack: put the map on a rectangle above the stack",
                            self.faces[id as usize].name
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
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
        let (mut bodies, faces, stacks) = bodies_and_faces(device).map_err(err)?;
        check_resolution(device, &bodies).map_err(err)?;
        check_mesh_contacts(&bodies).map_err(err)?;
        nest(&mut bodies).map_err(err)?;
        check_stacks(device, &bodies).map_err(err)?;
        let regions = regions(device, &bodies).map_err(err)?;
        let (lo, hi) = spectral_range(&device.sources);
        let dispersive = regions
            .iter()
            .any(|r| r.index.as_ref().is_some_and(|m| m.is_dispersive()));
        let mut scene = Scene {
            bodies,
            regions,
            faces,
            media: media::build_media(device, file)?,
            sources: Vec::new(),
            total_power_w: 0.0,
            nodes: WavelengthNodes::new(lo, hi, dispersive),
            lambda_ref: LAMBDA_REF.clamp(lo, hi),
            stacks,
            patterns: device.patterns.clone(),
            reflectances: device.reflectances.clone(),
            scatter: device.scatter.clone(),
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
        scene.check_ray_observers(device).map_err(err)?;
        scene.check_film_observers(device).map_err(err)?;
        Ok(scene)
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
                // The 8 corners of the start points' bounding box.
                Emitter::RayFile { frame, rays } => {
                    let [lo, hi] = rays.bbox;
                    (0..8)
                        .map(|k| {
                            let p = |a: usize| if k >> a & 1 == 0 { lo[a] } else { hi[a] };
                            c + frame.to_world(p(0), p(1), p(2))
                        })
                        .collect()
                }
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
}

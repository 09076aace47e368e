//! OBJ meshes: read (size-capped), parsed from memory, checked closed, and
//! their BVH built, once per process for the same file bytes and placement.

use std::path::PathBuf;
use std::sync::Arc;

use glam::DVec3;

use super::cache::Cache;
use crate::device::MeshSpec;
use crate::device::files::{MAX_MESH_BYTES, read_capped};
use crate::geometry::Mesh;
use crate::hash::{FNV_OFFSET, fnv1a};

/// Most triangles one mesh file may hold.
const MAX_TRIANGLES: usize = 20_000_000;

/// The file (path, length and FNV-1a hash of its bytes) and its placement.
#[derive(PartialEq)]
struct MeshKey {
    path: PathBuf,
    len: usize,
    hash: u64,
    scale: f64,
    translate: DVec3,
}

static MESHES: Cache<MeshKey, Arc<Mesh>> = Cache::new();

/// The mesh of `spec`, or what is wrong with its file (the message names it).
pub(super) fn load(spec: &MeshSpec) -> Result<Arc<Mesh>, String> {
    let shown = spec.path.display().to_string();
    let bytes = read_capped(&spec.path, MAX_MESH_BYTES).map_err(|e| format!("{shown}: {e}"))?;
    let key = MeshKey {
        path: spec.path.clone(),
        len: bytes.len(),
        hash: fnv1a(&bytes, FNV_OFFSET),
        scale: spec.scale,
        translate: spec.translate,
    };
    if let Some(mesh) = MESHES.get(&key) {
        return Ok(mesh);
    }
    let mesh = Arc::new(parse(&bytes, spec).map_err(|e| format!("{shown}: {e}"))?);
    MESHES.put(key, mesh.clone());
    Ok(mesh)
}

fn parse(bytes: &[u8], spec: &MeshSpec) -> Result<Mesh, String> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ..Default::default()
    };
    // Materials are not used: the loader refuses any mtllib.
    let (models, _) = tobj::load_obj_buf(&mut &bytes[..], &opts, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| format!("not a readable OBJ file: {e}"))?;
    let mut tris = Vec::new();
    for m in &models {
        let p = &m.mesh.positions;
        let idx = &m.mesh.indices;
        if idx.len() / 3 + tris.len() > MAX_TRIANGLES {
            return Err(format!("more than {MAX_TRIANGLES} triangles"));
        }
        let vert = |k: u32| -> Result<DVec3, String> {
            let k = k as usize * 3;
            if k + 2 >= p.len() {
                return Err("face references a missing vertex".into());
            }
            let v = DVec3::new(p[k] as f64, p[k + 1] as f64, p[k + 2] as f64);
            if !v.is_finite() {
                return Err("vertex is not finite".into());
            }
            Ok(v * spec.scale + spec.translate)
        };
        for f in idx.chunks_exact(3) {
            tris.push([vert(f[0])?, vert(f[1])?, vert(f[2])?]);
        }
    }
    if tris.is_empty() {
        return Err("contains no faces".into());
    }
    let Some(mesh) = Mesh::new(tris) else {
        return Err("every triangle has zero area".into());
    };
    // A body is a closed solid: an open or non-manifold surface has no
    // inside, and rays leak through it.
    let edges = mesh.edge_check();
    if edges.open + edges.non_manifold > 0 {
        let at = edges.example.unwrap_or_default();
        return Err(format!(
            "not a closed surface: {} edges belong to one triangle only and {} to more than two (first near ({:.4}, {:.4}, {:.4}) mm); every edge must be shared by exactly two triangles",
            edges.open, edges.non_manifold, at.x, at.y, at.z
        ));
    }
    Ok(mesh)
}

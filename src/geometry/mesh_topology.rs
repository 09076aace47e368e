//! A mesh's topology: its edges welded (vertices closer than 1e-7 of the
//! mesh's size are one), whether the surface is closed (every edge shared by
//! two triangles), and which way each triangle faces, out of the solid or in.

use std::collections::HashMap;

use glam::DVec3;

use super::mesh::Mesh;

/// What `Mesh::edge_check` found: edges with one triangle (a hole, an open
/// sheet) or with more than two (surfaces meeting along an edge), and a
/// vertex of the first such edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeCheck {
    pub open: usize,
    pub non_manifold: usize,
    pub example: Option<DVec3>,
}

/// An edge by its two welded end points, in order (`Mesh::orient_outward`).
type WeldedEdge = ([i64; 3], [i64; 3]);

impl Mesh {
    /// Which way each triangle's winding normal points, out of the solid or
    /// into it. Windings are made consistent over each connected surface
    /// (two triangles sharing an edge run it in opposite directions when
    /// wound alike; edges welded as in `edge_check`), and each surface's
    /// outside is found once: its seed triangle's normal points out when a
    /// point just off it along the normal is not inside (`contains`).
    pub(super) fn orient_outward(&self) -> Vec<f64> {
        let n = self.tris.len();
        let users = self.edge_users();
        let off = 1e-6 * (self.max - self.min).max_element();
        let mut sign = vec![0.0f64; n];
        let mut stack = Vec::new();
        for seed in 0..n {
            if sign[seed] != 0.0 {
                continue;
            }
            let v = &self.tris[seed];
            let normal = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
            let just_off = (v[0] + v[1] + v[2]) / 3.0 + self.center + off * normal;
            sign[seed] = if self.contains(just_off) { -1.0 } else { 1.0 };
            stack.push(seed);
            while let Some(i) = stack.pop() {
                for (e, forward) in self.welded_edges(&self.tris[i]) {
                    let Some(pair) = users.get(&e).filter(|u| u.len() == 2) else {
                        continue;
                    };
                    for &(j, fj) in pair {
                        let j = j as usize;
                        if j == i || sign[j] != 0.0 {
                            continue;
                        }
                        // Wound alike, the two run the edge in opposite directions.
                        sign[j] = if fj != forward { sign[i] } else { -sign[i] };
                        stack.push(j);
                    }
                }
            }
        }
        sign
    }
    /// A triangle's three edges a → b, each as its welded end points in
    /// order (vertices closer than 1e-7 of the mesh's size are one) and
    /// whether a → b runs that order.
    fn welded_edges(&self, t: &[DVec3; 3]) -> [(WeldedEdge, bool); 3] {
        let q = 1e-7 * (self.max - self.min).max_element().max(f64::MIN_POSITIVE);
        let key = |v: DVec3| -> [i64; 3] {
            let k = (v / q).round();
            [k.x as i64, k.y as i64, k.z as i64]
        };
        [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])].map(|(a, b)| {
            let (ka, kb) = (key(a), key(b));
            if ka <= kb {
                ((ka, kb), true)
            } else {
                ((kb, ka), false)
            }
        })
    }
    /// Every welded edge with the triangles that use it, each with the
    /// direction it runs the edge (`welded_edges`).
    fn edge_users(&self) -> HashMap<WeldedEdge, Vec<(u32, bool)>> {
        let mut users: HashMap<WeldedEdge, Vec<(u32, bool)>> =
            HashMap::with_capacity(3 * self.tris.len());
        for (i, t) in self.tris.iter().enumerate() {
            for (e, forward) in self.welded_edges(t) {
                users.entry(e).or_default().push((i as u32, forward));
            }
        }
        users
    }
    /// Triangle `prim`'s unit normal pointing out of the solid.
    #[cfg(test)]
    pub(super) fn outward_normal(&self, prim: u32) -> DVec3 {
        let v = &self.tris[prim as usize];
        self.outward[prim as usize] * (v[1] - v[0]).cross(v[2] - v[0]).normalize()
    }
    /// Whether the surface is closed: after welding vertices closer than
    /// 1e-7 of the mesh's size, every edge must be shared by exactly two
    /// triangles (zero-area triangles were dropped already).
    pub fn edge_check(&self) -> EdgeCheck {
        let q = 1e-7 * (self.max - self.min).max_element().max(f64::MIN_POSITIVE);
        let mut check = EdgeCheck {
            open: 0,
            non_manifold: 0,
            example: None,
        };
        for (&(a, _), users) in &self.edge_users() {
            match users.len() {
                2 => continue,
                1 => check.open += 1,
                _ => check.non_manifold += 1,
            }
            if check.example.is_none() {
                check.example =
                    Some(DVec3::new(a[0] as f64, a[1] as f64, a[2] as f64) * q + self.center);
            }
        }
        check
    }
}

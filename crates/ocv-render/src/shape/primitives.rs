//! Mitsuba's built-in meshes: `rectangle` ([-1,1]² at z = 0, normal +z) and `cube`
//! ([-1,1]³, outward normals, flat shading).

use super::mesh::{Mesh, MeshData};
use super::{Geometry, ShapeCommon};
use crate::math::Vec3;
use crate::scene::props::Props;
use crate::scene::SceneResult;

/// The unit rectangle: two triangles, counter-clockwise seen from +z.
pub fn rectangle() -> MeshData {
    MeshData {
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        normals: vec![Vec3::new(0.0, 0.0, 1.0); 4],
        uvs: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        indices: vec![[0, 1, 2], [2, 3, 0]],
    }
}

/// The cube [-1,1]³: 24 vertices (4 per face) so every face shades flat.
pub fn cube() -> MeshData {
    let mut d = MeshData::default();
    // (normal, two in-face axes) with u × v = normal for counter-clockwise winding.
    let faces = [
        (
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ),
        (
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 1.0, 0.0),
        ),
        (
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 0.0),
        ),
        (
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ),
        (
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ),
        (
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
        ),
    ];
    for (n, u, v) in faces {
        let base = d.positions.len() as u32;
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            d.positions.push(n + u * a + v * b);
            d.normals.push(n);
            d.uvs.push([0.5 * (a + 1.0), 0.5 * (b + 1.0)]);
        }
        d.indices.push([base, base + 1, base + 2]);
        d.indices.push([base + 2, base + 3, base]);
    }
    d
}

/// `rectangle`: `to_world`, `flip_normals`. Sampled by area, shaded and held by the BVH
/// as one parallelogram, as Mitsuba's.
pub fn rectangle_from_props(_p: &mut Props<'_>, c: &ShapeCommon) -> SceneResult<Geometry> {
    Ok(Geometry::Mesh(
        Mesh::new(rectangle(), &c.to_world, c.flip, true).as_parallelograms(),
    ))
}

/// `cube`: `to_world`, `flip_normals`. Each face shaded as a parallelogram and held by
/// the BVH as one primitive.
pub fn cube_from_props(_p: &mut Props<'_>, c: &ShapeCommon) -> SceneResult<Geometry> {
    Ok(Geometry::Mesh(
        Mesh::new(cube(), &c.to_world, c.flip, true).as_parallelograms(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windings_match_normals() {
        for d in [rectangle(), cube()] {
            for t in &d.indices {
                let p = t.map(|i| d.positions[i as usize]);
                let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
                assert!((n - d.normals[t[0] as usize]).length() < 1e-12, "{n:?}");
            }
        }
    }
}

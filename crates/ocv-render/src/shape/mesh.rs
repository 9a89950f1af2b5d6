//! Triangle meshes in world space, with Mitsuba's normal conventions.
//!
//! - Geometric normal of triangle (p0, p1, p2): `normalize((p1 − p0) × (p2 − p0))`.
//! - Vertex normals given by the file are interpolated for shading; a mesh without them
//!   gets smooth, angle-weighted vertex normals (as Mitsuba 3 computes them), unless
//!   `face_normals` is set, which shades with the geometric normal.
//! - `flip_normals` flips both.

use std::sync::OnceLock;

use super::{SurfaceNormals, SurfacePoint};
use crate::math::{Frame, Ray, Transform, Vec3};
use crate::sampling::{sample_discrete, square_to_triangle};
use crate::scene::props::Props;
use crate::scene::source::Loc;
use crate::scene::{SceneError, SceneResult, RESOURCE_HINT};

/// A triangle mesh.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Vertex positions (world space).
    pub positions: Vec<Vec3>,
    /// Vertex normals for shading (world space, unit), if any.
    pub normals: Option<Vec<Vec3>>,
    /// Texture coordinates per vertex, if any.
    pub uvs: Option<Vec<[f64; 2]>>,
    /// Triangles.
    pub indices: Vec<[u32; 3]>,
    /// Flip the normals (Mitsuba `flip_normals`).
    pub flip: bool,
    /// Total area.
    area: f64,
    /// Running sum of triangle areas, for area sampling: built on the first sample, so a
    /// mesh that emits nothing does not hold it (8 bytes per triangle).
    cdf: OnceLock<Vec<f64>>,
    /// A mesh made of parallelograms, triangles `2k` and `2k + 1` face `k` (Mitsuba's
    /// `rectangle` and `cube` under an affine `to_world`, texture coordinates `(u, v)` at
    /// `p0 + u·e1 + v·e2`, flat normals); empty for any other mesh. A hit's surface point
    /// is `(u, v)` read off its face's plane, with the constant normal and derivatives
    /// `e1`, `e2`, where a general mesh interpolates its triangle's vertices; the obvhs
    /// BVH holds each face as one primitive ([`Mesh::intersect_face`]); and a mesh
    /// of one face is sampled by area directly, as Mitsuba samples a rectangle, where a
    /// general mesh picks a triangle from its areas and warps a square onto it.
    parallelograms: Vec<Parallelogram>,
}

/// A face of [`Mesh::parallelograms`](Mesh#structfield.parallelograms).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Parallelogram {
    p0: Vec3,
    e1: Vec3,
    e2: Vec3,
    /// Unit normal, `flip_normals` applied.
    n: Vec3,
    /// The dual basis of `(e1, e2)` in the plane: `(q − p0)·a1 = u` and `(q − p0)·a2 = v`
    /// for `q = p0 + u·e1 + v·e2`.
    a1: Vec3,
    a2: Vec3,
    /// The shading frame of every point of the face: [`Frame::from_normal_tangent`] of its
    /// normal and `dp/du` (`e1`), as a hit would build it, made once.
    frame: Frame,
}

impl Parallelogram {
    /// The parallelogram of corner `p0` and edges `e1`, `e2`, if its fourth corner `c`
    /// is `p0 + e1 + e2` (within 1e-9 of the edges' lengths) and it has an area.
    fn new(p0: Vec3, e1: Vec3, e2: Vec3, c: Vec3, flip: bool) -> Option<Self> {
        let normal = e1.cross(e2);
        let n = normal.normalize();
        let scale = e1.length().max(e2.length());
        let off = (p0 + e1 + e2 - c).length();
        if !(n.length_squared() > 0.0 && off <= 1e-9 * scale) {
            return None;
        }
        let n2 = normal.length_squared();
        let n = if flip { -n } else { n };
        Some(Self {
            p0,
            e1,
            e2,
            n,
            a1: e2.cross(normal) / n2,
            a2: normal.cross(e1) / n2,
            frame: Frame::from_normal_tangent(n, e1),
        })
    }

    /// The distance along `ray` to the face in `(t_min, ray.t_max)`, and whether the hit
    /// lies in its second triangle (`[c, d, a]`, where `v > u`; the first, `[a, b, c]`,
    /// holds `v ≤ u` and so the diagonal), if hit: the plane's distance, then `(u, v)` by
    /// the dual basis, both in `[0, 1]`.
    #[inline]
    fn intersect(&self, ray: &Ray, t_min: f64) -> Option<(f64, bool)> {
        // (A ray parallel to the plane divides by zero: an infinite or NaN `t` fails.)
        let t = (self.p0 - ray.o).dot(self.n) / ray.d.dot(self.n);
        if !(t > t_min && t < ray.t_max) {
            return None;
        }
        let q = ray.o - self.p0 + ray.d * t;
        let (u, v) = (q.dot(self.a1), q.dot(self.a2));
        ((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)).then_some((t, v > u))
    }

    /// The face's bounds: its four corners'.
    fn bounds(&self) -> (Vec3, Vec3) {
        let corners = [self.e1, self.e2, self.e1 + self.e2].map(|e| self.p0 + e);
        corners.iter().fold((self.p0, self.p0), |(lo, hi), c| {
            (lo.zip(*c, f64::min), hi.zip(*c, f64::max))
        })
    }

    /// The surface point at `p` (on the plane).
    #[inline]
    fn surface(&self, p: Vec3) -> SurfacePoint {
        let q = p - self.p0;
        SurfacePoint {
            p,
            ng: self.n,
            ns: self.n,
            uv: [q.dot(self.a1), q.dot(self.a2)],
            dpdu: self.e1,
            dpdv: self.e2,
        }
    }
}

/// Raw mesh data as read from a file, in object space.
#[derive(Debug, Clone, Default)]
pub struct MeshData {
    /// Positions.
    pub positions: Vec<Vec3>,
    /// Vertex normals (may be empty).
    pub normals: Vec<Vec3>,
    /// Texture coordinates (may be empty).
    pub uvs: Vec<[f64; 2]>,
    /// Triangles.
    pub indices: Vec<[u32; 3]>,
}

impl Mesh {
    /// Builds a world-space mesh. Degenerate triangles are kept (they have zero area and
    /// are never hit or sampled).
    pub fn new(data: MeshData, to_world: &Transform, flip: bool, face_normals: bool) -> Self {
        let positions: Vec<Vec3> = data.positions.iter().map(|p| to_world.point(*p)).collect();
        let normals = if face_normals {
            None
        } else if !data.normals.is_empty() && data.normals.len() == positions.len() {
            Some(
                data.normals
                    .iter()
                    .map(|n| to_world.normal(*n).normalize())
                    .collect(),
            )
        } else {
            Some(smooth_normals(&positions, &data.indices))
        };
        let uvs = (data.uvs.len() == positions.len() && !data.uvs.is_empty()).then_some(data.uvs);
        let mut mesh = Self {
            positions,
            normals,
            uvs,
            indices: data.indices,
            flip,
            area: 0.0,
            cdf: OnceLock::new(),
            parallelograms: Vec::new(),
        };
        mesh.area = mesh.running_areas().last().unwrap_or(0.0);
        mesh
    }

    /// The mesh shaded as parallelograms when it is made of them, and sampled as one
    /// when it is one: each pair of triangles `[a, b, c]`, `[c, d, a]` with flat normals,
    /// texture coordinates (0, 0), (1, 0), (1, 1), (0, 1) (a `rectangle`'s, and each of a
    /// `cube`'s faces), and the fourth corner where a parallelogram's is, to rounding
    /// (`c = b + d − a` within 1e-9 of the edges' lengths). Any other mesh (a projective
    /// `to_world`, a degenerate face) is left as it is.
    pub fn as_parallelograms(mut self) -> Self {
        if self.normals.is_some()
            || self.indices.is_empty()
            || !self.indices.len().is_multiple_of(2)
        {
            return self;
        }
        let Some(uvs) = &self.uvs else {
            return self;
        };
        let faces: Option<Vec<Parallelogram>> = self
            .indices
            .chunks_exact(2)
            .map(|pair| {
                let [[a, b, c], [c2, d, a2]] = [pair[0], pair[1]];
                let corners = [a, b, c, d].map(|v| v as usize);
                let unit_uv =
                    corners.map(|v| uvs[v]) == [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
                if c2 != c || a2 != a || !unit_uv {
                    return None;
                }
                let [pa, pb, pc, pd] = corners.map(|v| self.positions[v]);
                Parallelogram::new(pa, pb - pa, pd - pa, pc, self.flip)
            })
            .collect();
        self.parallelograms = faces.unwrap_or_default();
        self
    }

    /// The running sum of the triangles' areas, triangle by triangle.
    fn running_areas(&self) -> impl Iterator<Item = f64> + '_ {
        self.indices.iter().scan(0.0, |total, tri| {
            let [a, b, c] = tri.map(|i| self.positions[i as usize]);
            *total += 0.5 * (b - a).cross(c - a).length();
            Some(*total)
        })
    }

    /// Total area.
    pub fn area(&self) -> f64 {
        self.area
    }

    #[inline]
    fn vertices(&self, i: usize) -> [Vec3; 3] {
        self.indices[i].map(|v| self.positions[v as usize])
    }

    /// Bounds of triangle `i`.
    pub fn triangle_bounds(&self, i: usize) -> (Vec3, Vec3) {
        let [a, b, c] = self.vertices(i);
        (
            a.zip(b, f64::min).zip(c, f64::min),
            a.zip(b, f64::max).zip(c, f64::max),
        )
    }

    /// Möller–Trumbore intersection with triangle `i`; on a mesh of parallelograms, the
    /// hits of its face ([`intersect_face`](Self::intersect_face)) that lie in it, so that
    /// every consumer of triangles (brute force, Embree's refinement, the per-shape tests)
    /// sees each hit of a face once, at the distance the BVH finds it.
    #[inline]
    pub fn intersect_triangle(&self, i: usize, ray: &Ray, t_min: f64) -> Option<f64> {
        if !self.parallelograms.is_empty() {
            return self
                .intersect_face(i / 2, ray, t_min)
                .and_then(|(t, tri)| (tri as usize == i).then_some(t));
        }
        self.intersect_indexed(self.indices[i], ray, t_min)
    }

    /// Faces of a mesh of parallelograms (see `as_parallelograms`; 0 for any other mesh):
    /// a BVH holds a face as one primitive, where it would hold its two triangles.
    pub fn faces(&self) -> usize {
        self.parallelograms.len()
    }

    /// Bounds of face `f` (`f < faces()`).
    pub fn face_bounds(&self, f: usize) -> (Vec3, Vec3) {
        self.parallelograms[f].bounds()
    }

    /// The distance along `ray` to face `f` in `(t_min, ray.t_max)` and the triangle
    /// (`2f` or `2f + 1`) the hit lies in, if hit (`f < faces()`).
    #[inline]
    pub fn intersect_face(&self, f: usize, ray: &Ray, t_min: f64) -> Option<(f64, u32)> {
        let (t, second) = self.parallelograms[f].intersect(ray, t_min)?;
        Some((t, 2 * f as u32 + u32::from(second)))
    }

    /// Möller–Trumbore intersection with the triangle of vertex indices `tri` (the BVH
    /// keeps each triangle's indices in its own order and calls this).
    #[inline]
    pub fn intersect_indexed(&self, tri: [u32; 3], ray: &Ray, t_min: f64) -> Option<f64> {
        let [p0, p1, p2] = tri.map(|v| self.positions[v as usize]);
        intersect_edges(p0, p1 - p0, p2 - p0, ray, t_min)
    }

    fn barycentrics(&self, i: usize, p: Vec3) -> [f64; 3] {
        let [a, b, c] = self.vertices(i);
        let (v0, v1, v2) = (b - a, c - a, p - a);
        let (d00, d01, d11) = (v0.dot(v0), v0.dot(v1), v1.dot(v1));
        let (d20, d21) = (v2.dot(v0), v2.dot(v1));
        let den = d00 * d11 - d01 * d01;
        if den == 0.0 {
            return [1.0, 0.0, 0.0];
        }
        let v = (d11 * d20 - d01 * d21) / den;
        let w = (d00 * d21 - d01 * d20) / den;
        [1.0 - v - w, v, w]
    }

    /// The position and normals of [`point_at`](Self::point_at): what an area light's
    /// sample needs, without the texture coordinates and derivatives (a rectangle's uv
    /// derivatives take six divisions).
    #[inline]
    fn normals_at(&self, i: usize, b: [f64; 3]) -> SurfaceNormals {
        let [a, bb, c] = self.vertices(i);
        let p = a * b[0] + bb * b[1] + c * b[2];
        let mut ng = (bb - a).cross(c - a).normalize();
        let idx = self.indices[i].map(|v| v as usize);
        let mut ns = match &self.normals {
            Some(n) => {
                let s = (n[idx[0]] * b[0] + n[idx[1]] * b[1] + n[idx[2]] * b[2]).normalize();
                if s.length_squared() > 0.0 {
                    s
                } else {
                    ng
                }
            }
            None => ng,
        };
        if self.flip {
            ng = -ng;
            ns = -ns;
        }
        SurfaceNormals { p, ng, ns }
    }

    fn point_at(&self, i: usize, b: [f64; 3]) -> SurfacePoint {
        let SurfaceNormals { p, ng, ns } = self.normals_at(i, b);
        let [a, bb, c] = self.vertices(i);
        let idx = self.indices[i].map(|v| v as usize);
        // Without texture coordinates the parameterisation is barycentric; with them,
        // (u, v) of the triangle (a degenerate one falls back to a basis around `ng`), as
        // Mitsuba's mesh.
        let (uv, dpdu, dpdv) = match &self.uvs {
            Some(t) => {
                let (t0, t1, t2) = (t[idx[0]], t[idx[1]], t[idx[2]]);
                let uv = [
                    t0[0] * b[0] + t1[0] * b[1] + t2[0] * b[2],
                    t0[1] * b[0] + t1[1] * b[1] + t2[1] * b[2],
                ];
                // dp/du from the uv parameterisation of the triangle.
                let (du02, dv02) = (t0[0] - t2[0], t0[1] - t2[1]);
                let (du12, dv12) = (t1[0] - t2[0], t1[1] - t2[1]);
                let det = du02 * dv12 - dv02 * du12;
                let dpdu = ((a - c) * dv12 - (bb - c) * dv02) / det;
                let dpdv = ((bb - c) * du02 - (a - c) * du12) / det;
                if det != 0.0 && dpdu.is_finite() && dpdv.is_finite() {
                    (uv, dpdu, dpdv)
                } else {
                    let f = crate::math::Frame::from_normal(ng);
                    (uv, f.s, f.t)
                }
            }
            None => ([b[1], b[2]], bb - a, c - a),
        };
        SurfacePoint {
            p,
            ng,
            ns,
            uv,
            dpdu,
            dpdv,
        }
    }

    /// The surface point at distance `t` along `ray` on triangle `i`.
    pub fn surface(&self, i: usize, ray: &Ray, t: f64) -> SurfacePoint {
        let p = ray.at(t);
        if let Some(face) = self.parallelograms.get(i / 2) {
            return face.surface(p);
        }
        self.triangle_surface(i, p)
    }

    /// [`Self::surface`] and its shading frame (`Frame::from_normal_tangent(ns, dpdu)`): a
    /// parallelogram's, made once, where a hit elsewhere builds it.
    #[inline]
    pub fn surface_frame(&self, i: usize, ray: &Ray, t: f64) -> (SurfacePoint, Frame) {
        let p = ray.at(t);
        if let Some(face) = self.parallelograms.get(i / 2) {
            return (face.surface(p), face.frame);
        }
        let sp = self.triangle_surface(i, p);
        (sp, Frame::from_normal_tangent(sp.ns, sp.dpdu))
    }

    /// The surface point at `p` on triangle `i` (not a parallelogram's): barycentrics,
    /// then the interpolated normals and uv.
    fn triangle_surface(&self, i: usize, p: Vec3) -> SurfacePoint {
        let b = self.barycentrics(i, p);
        let mut sp = self.point_at(i, b);
        sp.p = p;
        sp
    }

    /// A point uniform by area.
    pub fn sample_area(&self, u: [f64; 2]) -> SurfaceNormals {
        if let [Parallelogram { p0, e1, e2, n, .. }] = self.parallelograms[..] {
            return SurfaceNormals {
                p: p0 + e1 * u[0] + e2 * u[1],
                ng: n,
                ns: n,
            };
        }
        let cdf = self.cdf.get_or_init(|| self.running_areas().collect());
        let (i, u0) = sample_discrete(cdf, u[0]);
        let b = square_to_triangle([u0, u[1]]);
        self.normals_at(i, [1.0 - b[0] - b[1], b[0], b[1]])
    }
}

/// Möller–Trumbore intersection of `ray` with the triangle (p0, p0 + e1, p0 + e2): the
/// distance in `(t_min, ray.t_max)`, if hit.
#[inline]
fn intersect_edges(p0: Vec3, e1: Vec3, e2: Vec3, ray: &Ray, t_min: f64) -> Option<f64> {
    let pv = ray.d.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let tv = ray.o - p0;
    let u = tv.dot(pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = tv.cross(e1);
    let v = ray.d.dot(qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(qv) * inv;
    (t > t_min && t < ray.t_max).then_some(t)
}

/// Angle-weighted smooth vertex normals.
fn smooth_normals(positions: &[Vec3], indices: &[[u32; 3]]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for tri in indices {
        let p = tri.map(|i| positions[i as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        if n.length_squared() == 0.0 {
            continue;
        }
        for k in 0..3 {
            let e1 = (p[(k + 1) % 3] - p[k]).normalize();
            let e2 = (p[(k + 2) % 3] - p[k]).normalize();
            let angle = e1.dot(e2).clamp(-1.0, 1.0).acos();
            normals[tri[k] as usize] += n * angle;
        }
    }
    normals.into_iter().map(Vec3::normalize).collect()
}

/// The bytes of the mesh file a shape's `filename` names (relative to the scene file),
/// with the located string element for messages.
pub(crate) fn read_file<'a>(
    p: &mut Props<'a>,
    kind: &str,
) -> SceneResult<(Vec<u8>, String, &'a Loc)> {
    let (file, fnode) = p.string("filename")?.ok_or_else(|| {
        SceneError::at(
            &p.node().loc,
            format!("a {kind} shape needs a \"filename\" string"),
        )
    })?;
    let loc = fnode.attr("value").map_or(&fnode.loc, |a| &a.loc);
    let path = fnode.loc.dir().join(file);
    // A mesh file is not limited in bytes: its element counts are checked against its
    // size by each reader.
    let bytes = crate::scene::xml::read_regular_file(&path, None, "mesh")
        .map_err(|e| SceneError::at(loc, e.message).hint(RESOURCE_HINT))?;
    Ok((bytes, path.display().to_string(), loc))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code: a failure is a test failure")]

    use super::*;
    use crate::shape::primitives::{cube, rectangle};

    fn placed() -> Transform {
        let s = Transform::scale(Vec3::new(1.5, 0.8, 1.0)).unwrap();
        let r = Transform::rotate(Vec3::new(1.0, 2.0, -0.5), 37.0).unwrap();
        Transform::translate(Vec3::new(0.3, -2.0, 5.0)).then_after(&r.then_after(&s))
    }

    /// `data` placed by [`placed`] as the loader builds a `rectangle` or `cube` (its
    /// faces as parallelograms) and as plain triangles, for comparing the two.
    fn faces_and_triangles(data: MeshData, flip: bool) -> (Mesh, Mesh) {
        let t = placed();
        let faces = Mesh::new(data.clone(), &t, flip, true).as_parallelograms();
        (faces, Mesh::new(data, &t, flip, true))
    }

    /// The parallelogram's surface point `a` on triangle `i` is the triangles' `b` to
    /// rounding: normals, uv derivatives (1e-9 relative) and uv (1e-9).
    fn assert_same_surface(a: &SurfacePoint, b: &SurfacePoint, i: usize) {
        let close = |x: Vec3, y: Vec3| (x - y).length() < 1e-9 * (1.0 + y.length());
        assert!(
            close(a.ng, b.ng)
                && close(a.ns, b.ns)
                && close(a.dpdu, b.dpdu)
                && close(a.dpdv, b.dpdv)
                && (a.uv[0] - b.uv[0]).abs() < 1e-9
                && (a.uv[1] - b.uv[1]).abs() < 1e-9,
            "triangle {i}: {a:?} against the triangles' {b:?}"
        );
    }

    /// A rectangle under an affine `to_world` is sampled and shaded as its parallelogram:
    /// the unit square's corners go to the transformed corners, the normals are the
    /// triangles', every point is on one of the triangles (a ray along the normal hits it
    /// there), and the hit's surface point is the triangles' to rounding.
    #[test]
    fn a_rectangle_is_sampled_as_its_parallelogram() {
        let t = placed();
        for flip in [false, true] {
            let (mesh, triangles) = faces_and_triangles(rectangle(), flip);
            assert!(mesh.parallelograms.len() == 1 && triangles.parallelograms.is_empty());
            for (u, corner) in [
                ([0.0, 0.0], [-1.0, -1.0]),
                ([1.0, 0.0], [1.0, -1.0]),
                ([0.0, 1.0], [-1.0, 1.0]),
                ([1.0, 1.0], [1.0, 1.0]),
            ] {
                let p = mesh.sample_area(u).p;
                let want = t.point(Vec3::new(corner[0], corner[1], 0.0));
                assert!((p - want).length() < 1e-12, "{u:?}: {p:?} against {want:?}");
            }
            let tri = triangles.sample_area([0.3, 0.6]);
            for k in 0..64 {
                let u = [
                    (f64::from(k % 8) + 0.5) / 8.0,
                    (f64::from(k / 8) + 0.25) / 8.0,
                ];
                let s = mesh.sample_area(u);
                assert!(
                    (s.ng - tri.ng).length() < 1e-12 && s.ns == s.ng,
                    "{s:?} {tri:?}"
                );
                let ray = Ray::new(s.p + s.ng, -s.ng);
                let hit = (0..2).find_map(|i| Some((i, mesh.intersect_triangle(i, &ray, 0.0)?)));
                assert!(
                    hit.is_some_and(|(_, d)| (d - 1.0).abs() < 1e-9),
                    "{u:?}: {hit:?}"
                );
                // The hit's surface point is the triangles' (uv, derivatives, normals), and
                // its uv is where the sample was drawn.
                let (i, d) = hit.unwrap();
                let (a, b) = (mesh.surface(i, &ray, d), triangles.surface(i, &ray, d));
                assert_same_surface(&a, &b, i);
                assert_eq!(a.p, b.p);
                for k in 0..2 {
                    assert!(
                        (a.uv[k] - u[k]).abs() < 1e-9,
                        "uv {:?} drawn at {u:?}",
                        a.uv
                    );
                }
            }
        }
    }

    /// A cube's six faces are shaded as parallelograms: a hit's surface point on every
    /// triangle is the triangles' to rounding. With six faces it is still sampled by its
    /// triangles (the same points bit for bit).
    #[test]
    fn a_cube_is_shaded_as_six_parallelograms() {
        for flip in [false, true] {
            let (mesh, triangles) = faces_and_triangles(cube(), flip);
            assert_eq!(mesh.parallelograms.len(), 6);
            for i in 0..mesh.indices.len() {
                for b in [[0.2, 0.3, 0.5], [0.6, 0.3, 0.1], [0.1, 0.1, 0.8]] {
                    let n = triangles.normals_at(i, b);
                    let ray = Ray::new(n.p + n.ng * 0.5, -n.ng);
                    let d = mesh.intersect_triangle(i, &ray, 0.0).unwrap();
                    let (a, b) = (mesh.surface(i, &ray, d), triangles.surface(i, &ray, d));
                    assert_same_surface(&a, &b, i);
                }
            }
            for u in [[0.1, 0.7], [0.55, 0.2], [0.93, 0.48]] {
                assert_eq!(mesh.sample_area(u), triangles.sample_area(u));
            }
        }
    }

    /// A face of a mesh of parallelograms is hit where its two triangles are: random rays
    /// at a placed cube (flipped and not) and a rectangle hit a face exactly when
    /// Möller–Trumbore hits one of its triangles (but within 1e-9 of an edge), at the
    /// same distance to 1e-12 (relative, or absolute below 1) and on the same triangle (but within 1e-9 of the
    /// diagonal); and of the two triangles' tests exactly one gives the face's hit.
    #[test]
    fn a_face_is_hit_where_its_triangles_are() {
        let t = placed();
        let mut rng = ocv_estimators::testbed::Rng::new(23, 0);
        let mut next = || rng.uniform();
        let (mut hits, mut diagonal) = (0, 0);
        for (data, flip) in [(cube(), false), (cube(), true), (rectangle(), false)] {
            let (mesh, triangles) = faces_and_triangles(data, flip);
            assert_eq!(mesh.faces() * 2, mesh.indices.len());
            let centre = t.point(Vec3::ZERO);
            for _ in 0..20_000 {
                let o = centre + Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 8.0;
                let target = centre + Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 3.0;
                let ray = Ray::new(o, (target - o).normalize());
                for f in 0..mesh.faces() {
                    let face = mesh.intersect_face(f, &ray, 0.0);
                    let tris = [2 * f, 2 * f + 1]
                        .map(|i| triangles.intersect_triangle(i, &ray, 0.0).map(|d| (d, i)));
                    let mt = tris[0].or(tris[1]);
                    // Where the hit point lies in the face's (u, v).
                    let uv = |d: f64| {
                        let q = ray.at(d) - mesh.parallelograms[f].p0;
                        let g = mesh.parallelograms[f];
                        (q.dot(g.a1), q.dot(g.a2))
                    };
                    let near_edge = |(u, v): (f64, f64)| {
                        [u, v, 1.0 - u, 1.0 - v].iter().any(|e| e.abs() < 1e-9)
                    };
                    match (face, mt) {
                        (Some((d, i)), Some((dm, im))) => {
                            hits += 1;
                            // (Rounding scales with the coordinates, a few units here,
                            // not with the distance: origins lie close to the faces too.)
                            assert!(
                                (d - dm).abs() <= 1e-12 * (1.0 + dm),
                                "face {f}: {d} against {dm}"
                            );
                            // The face's frame, made once, is the one its hit's surface
                            // point gives (exactly: no NaN here), as the triangles' is.
                            for (m, i, d) in [(&mesh, i as usize, d), (&triangles, im, dm)] {
                                let (sp, frame) = m.surface_frame(i, &ray, d);
                                assert_eq!(sp, m.surface(i, &ray, d));
                                assert_eq!(frame, Frame::from_normal_tangent(sp.ns, sp.dpdu));
                            }
                            let (u, v) = uv(d);
                            if (u - v).abs() < 1e-9 {
                                diagonal += 1;
                            } else {
                                assert_eq!(i as usize, im, "face {f} at uv {:?}", (u, v));
                            }
                        }
                        (Some((d, _)), None) => assert!(near_edge(uv(d)), "{f}: {:?}", uv(d)),
                        (None, Some((dm, _))) => {
                            assert!(near_edge(uv(dm)), "{f}: {:?}", uv(dm))
                        }
                        (None, None) => {}
                    }
                    let given: Vec<_> = (0..2)
                        .filter_map(|k| mesh.intersect_triangle(2 * f + k, &ray, 0.0))
                        .collect();
                    assert_eq!(given, face.map(|(d, _)| d).into_iter().collect::<Vec<_>>());
                }
            }
        }
        assert!(
            hits > 20_000 && diagonal < 10,
            "{hits} hits, {diagonal} on a diagonal"
        );
    }

    /// Under a projective `to_world` the four corners are no parallelogram: the mesh is
    /// sampled by its triangles, as any mesh.
    #[test]
    fn a_projective_rectangle_is_sampled_by_its_triangles() {
        let mut m = [[0.0; 4]; 4];
        for (i, row) in m.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        m[3][0] = 0.2;
        m[3][3] = 2.0;
        let t = Transform::from_matrix(m).unwrap();
        let mesh = Mesh::new(rectangle(), &t, false, true).as_parallelograms();
        assert!(mesh.parallelograms.is_empty());
        let affine = Mesh::new(rectangle(), &placed(), false, true).as_parallelograms();
        assert!(affine.parallelograms.len() == 1);
    }
}

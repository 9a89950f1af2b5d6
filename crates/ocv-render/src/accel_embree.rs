//! The Intel Embree 3 backend (cargo feature `embree`, Debian package `libembree-dev`).
//!
//! Triangle meshes go to Embree; analytic shapes (spheres, disks) are few and tested
//! directly. Embree's f32 hit is refined in f64 on our own geometry, so both backends report
//! the same distances. `for_each_hit` (used for the densities of mesh lights) tests the
//! light's primitives directly. The Embree device and scene live as long as the process
//! (they are leaked on purpose: the safe bindings borrow the device for the scene's life).

use cgmath::{Vector3, Vector4};
use embree::{
    CommittedScene, Device, Geometry as EmbreeGeometry, IntersectContext, Ray as ERay, RayHit,
    Scene, TriangleMesh,
};

use crate::accel::{traceable, Hit, Intersector};
use crate::math::{Ray, Vec3};
use crate::shape::Geometry;

/// Embree-backed intersection.
pub struct EmbreeBvh {
    scene: &'static CommittedScene<'static>,
    /// Embree geometry id → shape index.
    geom_shape: Vec<u32>,
    /// Shapes Embree does not hold (analytic).
    analytic: Vec<u32>,
}

fn v32(v: Vec3) -> Vector3<f32> {
    Vector3::new(v.x as f32, v.y as f32, v.z as f32)
}

fn tfar(ray: &Ray) -> f32 {
    if ray.t_max.is_finite() {
        (ray.t_max as f32) * (1.0 + 1e-6) + 1e-6
    } else {
        f32::INFINITY
    }
}

impl EmbreeBvh {
    /// Builds an Embree scene over every mesh of `shapes`.
    pub fn build(shapes: &[Geometry]) -> Self {
        let device: &'static Device = Box::leak(Box::new(Device::new()));
        let mut scene = Scene::new(device);
        let mut geom_shape = Vec::new();
        let mut analytic = Vec::new();
        for (s, g) in shapes.iter().enumerate() {
            let Geometry::Mesh(m) = g else {
                analytic.push(s as u32);
                continue;
            };
            let mut mesh = TriangleMesh::unanimated(device, m.indices.len(), m.positions.len());
            {
                let mut vb = mesh.vertex_buffer.map();
                for (i, p) in m.positions.iter().enumerate() {
                    vb[i] = Vector4::new(p.x as f32, p.y as f32, p.z as f32, 0.0);
                }
            }
            {
                let mut ib = mesh.index_buffer.map();
                for (i, t) in m.indices.iter().enumerate() {
                    ib[i] = Vector3::new(t[0], t[1], t[2]);
                }
            }
            let mut geometry = EmbreeGeometry::Triangle(mesh);
            geometry.commit();
            let id = scene.attach_geometry(geometry) as usize;
            if geom_shape.len() <= id {
                geom_shape.resize(id + 1, u32::MAX);
            }
            geom_shape[id] = s as u32;
        }
        let scene: &'static Scene<'static> = Box::leak(Box::new(scene));
        let committed: &'static CommittedScene<'static> = Box::leak(Box::new(scene.commit()));
        Self {
            scene: committed,
            geom_shape,
            analytic,
        }
    }

    fn analytic_hit(&self, shapes: &[Geometry], ray: &mut Ray) -> Option<Hit> {
        let mut best = None;
        for &s in &self.analytic {
            if let Some(t) = shapes[s as usize].intersect(0, ray, 0.0) {
                ray.t_max = t;
                best = Some(Hit {
                    t,
                    shape: s,
                    prim: 0,
                });
            }
        }
        best
    }
}

impl Intersector for EmbreeBvh {
    fn intersect(&self, shapes: &[Geometry], ray: &Ray) -> Option<Hit> {
        if !traceable(ray) {
            return None;
        }
        let mut r = *ray;
        let mut best = self.analytic_hit(shapes, &mut r);
        let mut rh = RayHit::new(ERay::segment(v32(r.o), v32(r.d), 0.0, tfar(&r)));
        self.scene
            .intersect(&mut IntersectContext::incoherent(), &mut rh);
        if rh.hit.hit() {
            let shape = self
                .geom_shape
                .get(rh.hit.geomID as usize)
                .copied()
                .unwrap_or(u32::MAX);
            if shape != u32::MAX {
                let prim = rh.hit.primID;
                // Refine in f64; keep Embree's distance where f64 misses an edge it hit.
                let t = shapes[shape as usize]
                    .intersect(prim as usize, &r, 0.0)
                    .unwrap_or_else(|| f64::from(rh.ray.tfar));
                if t > 0.0 && t < r.t_max {
                    best = Some(Hit { t, shape, prim });
                }
            }
        }
        best
    }

    fn occluded(&self, shapes: &[Geometry], ray: &Ray) -> bool {
        if !traceable(ray) {
            return false;
        }
        let mut r = *ray;
        if self.analytic_hit(shapes, &mut r).is_some() {
            return true;
        }
        // Shadow rays end just short of their target in f32 too (the target's own surface
        // lies a rounding error beyond it).
        let end = if ray.t_max.is_finite() {
            (ray.t_max as f32) * (1.0 - 2e-6)
        } else {
            f32::INFINITY
        };
        let mut er = ERay::segment(v32(ray.o), v32(ray.d), 0.0, end);
        self.scene
            .occluded(&mut IntersectContext::incoherent(), &mut er);
        er.tfar == f32::NEG_INFINITY
    }

    fn for_each_hit(&self, shapes: &[Geometry], ray: &Ray, shape: u32, f: &mut dyn FnMut(Hit)) {
        crate::accel::BruteForce.for_each_hit(shapes, ray, shape, f);
    }

    fn name(&self) -> &'static str {
        "embree3"
    }
}

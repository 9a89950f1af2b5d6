//! Light components of a deterministic mixture: the lights of a scene grouped into at
//! most a given number of components, each sampling its lights in proportion to power,
//! with the exact density of the group for any direction. Used by `dms` (and meant for
//! every integrator that samples lights as mixture components). pbrt keeps the same
//! concern in its light samplers.
//!
//! Point lights cannot be mixture components (no density); they are listed apart.
//! Environments form their own groups; area lights are grouped by recursive median splits
//! of their positions along the widest axis when there are more than fit.

use std::cell::OnceCell;

use arrayvec::ArrayVec;

use crate::emitter::area::{ball_cull, cone_pdf, sphere_cull, SphereCone};
use crate::emitter::{AreaLight, DirectionSample, Emitter};
use crate::math::Vec3;
use crate::sampling::sample_discrete;
use crate::scene::Scene;
use crate::shape::{Geometry, Sphere};

/// The light components of one scene.
#[derive(Debug, Clone, PartialEq)]
pub struct LightComponents {
    /// Light groups, one mixture component each.
    pub groups: Vec<Group>,
    /// Point lights (outside the mixture).
    pub point_lights: Vec<usize>,
}

impl LightComponents {
    /// Groups the non-delta emitters into at most `max_groups` components.
    pub fn new(
        geometry: &[crate::shape::Geometry],
        emitters: &[Emitter],
        max_groups: usize,
    ) -> Self {
        let point_lights: Vec<usize> = (0..emitters.len())
            .filter(|&i| emitters[i].is_delta())
            .collect();
        let others: Vec<(usize, Vec3)> = (0..emitters.len())
            .filter(|&i| !emitters[i].is_delta())
            .map(|i| {
                let c = match &emitters[i] {
                    Emitter::Area(a) => center(&geometry[a.shape]),
                    _ => Vec3::ZERO,
                };
                (i, c)
            })
            .collect();
        // Environments form their own group; area lights are grouped when there are many.
        let (envs, areas): (Vec<_>, Vec<_>) = others
            .into_iter()
            .partition(|(i, _)| emitters[*i].is_environment());
        let mut group_ids: Vec<Vec<usize>> = envs.into_iter().map(|(i, _)| vec![i]).collect();
        let room = max_groups.saturating_sub(group_ids.len()).max(1);
        if !areas.is_empty() {
            if areas.len() <= room {
                group_ids.extend(areas.into_iter().map(|(i, _)| vec![i]));
            } else {
                group_lights(areas, room, &mut group_ids);
            }
        }
        let groups: Vec<Group> = group_ids
            .into_iter()
            .map(|lights| {
                let w: Vec<f64> = lights
                    .iter()
                    .map(|&l| power(geometry, &emitters[l]))
                    .collect();
                let total: f64 = w.iter().sum();
                let probs: Vec<f64> = if total > 0.0 {
                    w.iter().map(|x| x / total).collect()
                } else {
                    vec![1.0 / lights.len() as f64; lights.len()]
                };
                let mut acc = 0.0;
                let cdf = probs
                    .iter()
                    .map(|p| {
                        acc += p;
                        acc
                    })
                    .collect();
                let balls = lights
                    .iter()
                    .map(|&l| ball(geometry, &emitters[l]))
                    .collect();
                Group {
                    lights,
                    probs,
                    cdf,
                    balls,
                }
            })
            .collect();
        Self {
            groups,
            point_lights,
        }
    }
}

/// Lights sampled as one component.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Emitter indices.
    pub lights: Vec<usize>,
    /// Selection probabilities.
    pub probs: Vec<f64>,
    cdf: Vec<f64>,
    /// Per light, a ball holding its shape (centre, radius) where the shape is not a
    /// sphere (a rectangle, disk or mesh light): a direction from a point that misses the
    /// ball misses the light ([`GroupsAt`]).
    balls: Vec<Option<(Vec3, f64)>>,
}

fn power(scene_geometry: &[crate::shape::Geometry], e: &Emitter) -> f64 {
    match e {
        Emitter::Area(a) => a.radiance.luminance().max(0.0) * scene_geometry[a.shape].area(),
        _ => 1.0,
    }
}

/// The bounding box of a shape's primitives.
fn bounds(g: &crate::shape::Geometry) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f64::INFINITY);
    let mut hi = Vec3::splat(f64::NEG_INFINITY);
    for i in 0..g.primitive_count() {
        let (a, b) = g.bounds(i);
        lo = lo.zip(a, f64::min);
        hi = hi.zip(b, f64::max);
    }
    (lo, hi)
}

fn center(g: &crate::shape::Geometry) -> Vec3 {
    let (lo, hi) = bounds(g);
    (lo + hi) * 0.5
}

/// [`Group::balls`]' ball of an emitter: around its shape's bounding box, for area lights
/// whose shape is not a sphere.
fn ball(geometry: &[crate::shape::Geometry], e: &Emitter) -> Option<(Vec3, f64)> {
    let Emitter::Area(a) = e else {
        return None;
    };
    let g = &geometry[a.shape];
    if matches!(g, Geometry::Sphere(_)) || g.primitive_count() == 0 {
        return None;
    }
    let (lo, hi) = bounds(g);
    let radius = (hi - lo).length() * 0.5;
    (radius.is_finite() && radius > 0.0).then_some(((lo + hi) * 0.5, radius))
}

/// Splits `lights` into `k` groups by recursive median splits of their positions.
fn group_lights(mut lights: Vec<(usize, Vec3)>, k: usize, out: &mut Vec<Vec<usize>>) {
    if k <= 1 || lights.len() <= 1 {
        out.push(lights.into_iter().map(|(i, _)| i).collect());
        return;
    }
    let lo = lights
        .iter()
        .fold(Vec3::splat(f64::INFINITY), |a, (_, c)| a.zip(*c, f64::min));
    let hi = lights
        .iter()
        .fold(Vec3::splat(f64::NEG_INFINITY), |a, (_, c)| {
            a.zip(*c, f64::max)
        });
    let ext = hi - lo;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    lights.sort_by(|a, b| a.1[axis].total_cmp(&b.1[axis]).then(a.0.cmp(&b.0)));
    let k_left = k / 2;
    let split = (lights.len() * k_left / k).clamp(1, lights.len() - 1);
    let right = lights.split_off(split);
    group_lights(lights, k_left, out);
    group_lights(right, k - k_left, out);
}

impl Group {
    /// Draws one light of the group (by `u1`) and a direction towards it (by `u2`).
    pub fn sample_direction(
        &self,
        scene: &Scene,
        p: Vec3,
        u1: f64,
        u2: [f64; 2],
    ) -> Option<DirectionSample> {
        let (k, _) = sample_discrete(&self.cdf, u1);
        scene.emitters[self.lights[k]].sample_direction(&scene.geometry, p, u2)
    }

    /// The group's density of direction `d` from `p`: the mixture of its lights'
    /// occlusion-independent densities.
    pub fn pdf(&self, scene: &Scene, p: Vec3, d: Vec3) -> f64 {
        self.lights
            .iter()
            .zip(&self.probs)
            .map(|(&l, q)| q * scene.emitter_pdf(l, p, d))
            .sum()
    }
}

/// Lights a [`GroupsAt`] keeps a view of (a sphere's cone, another light's bounding
/// cone), over all its groups: a group whose lights no longer fit is sampled and evaluated
/// as [`Group`] does. (Some 11 KB on the stack of a shading point, of which only the
/// lights' entries are written.)
pub const CONES_AT: usize = 64;

/// Most groups a [`GroupsAt`] sees: a plan's components less the BSDF's.
const GROUPS_AT: usize = super::dms::MAX_COMPONENTS - 1;

/// A sphere light seen from a shading point, for [`GroupsAt`].
#[derive(Debug, Clone)]
struct ConeAt<'a> {
    light: &'a AreaLight,
    sphere: &'a Sphere,
    /// What its sampling uses, made when the light is first sampled from the point (most
    /// of 64 lights are not, in 16 samples; made for all, it was a third of seeing them).
    cone: OnceCell<SphereCone>,
    /// What its density is for a direction into the cone.
    pdf: f64,
    /// Directions `d` with `d·w < cos` miss it ([`sphere_cull`]; −∞: none ruled out).
    w: Vec3,
    cos: f64,
}

/// A light of a group seen from a shading point, for [`GroupsAt`].
#[derive(Debug, Clone)]
enum LightAt<'a> {
    /// A sphere seen from outside.
    Sphere(ConeAt<'a>),
    /// Another area light, outside its bounding ball: directions `d` with `d·w < cos`
    /// miss it ([`ball_cull`]), and others are evaluated as [`Group`] does.
    Bounded { w: Vec3, cos: f64 },
}

impl<'a> LightAt<'a> {
    /// Light `k` of `group` seen from `p`, where there is something to keep.
    fn new(scene: &'a Scene, group: &Group, k: usize, p: Vec3) -> Option<Self> {
        match group.balls[k] {
            Some((center, radius)) => {
                let (w, cos) = ball_cull(center, radius, p, 0.0)?;
                Some(Self::Bounded { w, cos })
            }
            None => ConeAt::new(scene, group.lights[k], p).map(Self::Sphere),
        }
    }
}

impl<'a> ConeAt<'a> {
    /// Light `l` of `scene` seen from `p`: `None` unless a sphere seen from outside.
    fn new(scene: &'a Scene, l: usize, p: Vec3) -> Option<Self> {
        let Emitter::Area(light) = &scene.emitters[l] else {
            return None;
        };
        let Geometry::Sphere(sphere) = &scene.geometry[light.shape] else {
            return None;
        };
        // Where a sphere has a cone.
        sphere.is_outside(p).then(|| {
            let (w, cos) = sphere_cull(sphere, p, 0.0).unwrap_or((Vec3::ZERO, f64::NEG_INFINITY));
            Self {
                light,
                sphere,
                cone: OnceCell::new(),
                pdf: cone_pdf(sphere, p),
                w,
                cos,
            }
        })
    }
}

/// A plan's light groups seen from one shading point: the cones of their sphere lights
/// (seen from outside) computed once for all the point's samples, where [`Group`]
/// computes them for every sample (`dms` on a room lit by five small spheres took 1.12×
/// the time that way; with 64 sphere lights, 60% of a render went to computing them per
/// sample while groups of more than four lights had none here). The same numbers, in the
/// same order, as [`Group`]'s.
#[derive(Debug, Clone)]
pub struct GroupsAt<'a> {
    groups: &'a [Group],
    p: Vec3,
    cones: ArrayVec<Option<LightAt<'a>>, CONES_AT>,
    /// Per group seen, its lights' cones in `cones` (start, count; 0 for none, then the
    /// group is evaluated as [`Group`] does, as are the groups past the last seen).
    ranges: ArrayVec<(u8, u8), GROUPS_AT>,
}

impl<'a> GroupsAt<'a> {
    /// `groups` from `p`, with no cones yet: [`see`](Self::see) computes them; without,
    /// every group is sampled and evaluated as [`Group`] does (one sample gains nothing
    /// by them).
    pub fn new(groups: &'a [Group], p: Vec3) -> Self {
        Self {
            groups,
            p,
            cones: ArrayVec::new(),
            ranges: ArrayVec::new(),
        }
    }

    /// Computes the cones of the groups' sphere lights, group by group while they fit.
    pub fn see(&mut self, scene: &'a Scene) {
        let p = self.p;
        for g in self.groups.iter().take(GROUPS_AT) {
            let start = self.cones.len();
            let range = if g.lights.len() <= self.cones.remaining_capacity() {
                self.cones
                    .extend((0..g.lights.len()).map(|k| LightAt::new(scene, g, k, p)));
                (start as u8, g.lights.len() as u8)
            } else {
                (0, 0)
            };
            self.ranges.push(range);
        }
    }

    /// Group `c`'s cones, one per light (empty where it has none).
    #[inline]
    fn cones_of(&self, c: usize) -> &[Option<LightAt<'a>>] {
        match self.ranges.get(c) {
            Some(&(start, n)) => &self.cones[start as usize..start as usize + n as usize],
            None => &[],
        }
    }

    /// [`Group::sample_direction`] of group `c` from the point.
    #[inline]
    pub fn sample_direction(
        &self,
        scene: &Scene,
        c: usize,
        u1: f64,
        u2: [f64; 2],
    ) -> Option<DirectionSample> {
        let group = &self.groups[c];
        let (k, _) = sample_discrete(&group.cdf, u1);
        match self.cones_of(c).get(k) {
            Some(Some(LightAt::Sphere(at))) => {
                let cone = at
                    .cone
                    .get_or_init(|| SphereCone::from_outside(at.sphere, self.p));
                Some(at.light.sample_cone(at.sphere, cone, self.p, u2))
            }
            _ => scene.emitters[group.lights[k]].sample_direction(&scene.geometry, self.p, u2),
        }
    }

    /// [`Group::pdf`] of group `c` for direction `d` from the point.
    #[inline]
    pub fn pdf(&self, scene: &Scene, c: usize, d: Vec3) -> f64 {
        let p = self.p;
        let group = &self.groups[c];
        let cones = self.cones_of(c);
        group
            .lights
            .iter()
            .zip(&group.probs)
            .enumerate()
            .map(|(k, (&l, q))| {
                q * match cones.get(k) {
                    // (`!(<)`: a NaN product must not rule the light out.)
                    Some(Some(LightAt::Sphere(cone))) => {
                        if !(d.dot(cone.w) < cone.cos) && cone.sphere.hit_from_outside(p, d) {
                            cone.pdf
                        } else {
                            0.0
                        }
                    }
                    // A direction that misses the ball crosses the light nowhere: the
                    // density's sum of crossings is 0.
                    Some(Some(LightAt::Bounded { w, cos })) if d.dot(*w) < *cos => 0.0,
                    _ => scene.emitter_pdf(l, p, d),
                }
            })
            .sum()
    }
}

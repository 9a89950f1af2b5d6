//! Known-answer integration problems: the proving ground of every estimator.
//!
//! Each [`Problem`] is an RGB integrand with an exactly known integral and a mixture of
//! 2–5 sampling components on `[0,1]`, `[0,1]²` or the sphere of directions — including
//! components that are poor everywhere, components that vanish on half the domain, and
//! integrands that vanish on large regions (occlusion). The tests, the benchmark and the
//! `ocv integrals` command all draw from here, with a counter-based random number
//! generator so that every estimator sees the same samples (common random numbers).

use std::f64::consts::PI;

use crate::{Estimator, EstimatorError, MixtureLayout, Rgb, Sample};

/// A point of the domain: `[x, 0, 0]` on the interval, `[x, y, 0]` on the square, a unit
/// vector on the sphere.
pub type Point = [f64; 3];

/// Largest number of components of a testbed problem.
pub const MAX_COMPONENTS: usize = 8;

/// Random numbers as a pure function of `(seed, stream, index)`: SplitMix64 of a counter.
#[derive(Debug, Clone)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// The generator of stream `stream` under `seed`.
    pub fn new(seed: u64, stream: u64) -> Self {
        Self {
            state: mix(seed ^ mix(stream.wrapping_add(0x632b_e59b_d9b4_e019))),
        }
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix(self.state)
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A sampling component with its exact density.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Density {
    /// `p(x) = 1` on `[0,1]`.
    Uniform1,
    /// `p(x) = (k+1) x^k` on `[0,1]`.
    Power1(f64),
    /// `p(x) = 3 (1−x)²` on `[0,1]`.
    Falling1,
    /// `p(x) = 2` on `[0, ½)`, zero on the other half.
    LeftHalf1,
    /// `p = 1` on `[0,1]²`.
    Uniform2,
    /// `p = 4xy` on `[0,1]²`.
    Bilinear2,
    /// `p = 2` on `x ≥ ½`, zero on the other half.
    RightHalf2,
    /// `1/(4π)` on the sphere.
    UniformSphere,
    /// `cos θ / π` on the upper (z > 0) hemisphere, zero below.
    CosineHemisphere,
    /// Uniform in the cone of directions within angle `acos(cos_max)` of `axis` (the
    /// solid-angle density of sampling a spherical light).
    Cone {
        /// Unit axis.
        axis: Point,
        /// Cosine of the half-angle.
        cos_max: f64,
    },
}

impl Density {
    /// Draws a point from two uniform numbers.
    pub fn sample(&self, u: [f64; 2]) -> Point {
        match *self {
            Self::Uniform1 => [u[0], 0.0, 0.0],
            Self::Power1(k) => [u[0].powf(1.0 / (k + 1.0)), 0.0, 0.0],
            Self::Falling1 => [1.0 - (1.0 - u[0]).cbrt(), 0.0, 0.0],
            Self::LeftHalf1 => [0.5 * u[0], 0.0, 0.0],
            Self::Uniform2 => [u[0], u[1], 0.0],
            Self::Bilinear2 => [u[0].sqrt(), u[1].sqrt(), 0.0],
            Self::RightHalf2 => [0.5 + 0.5 * u[0], u[1], 0.0],
            Self::UniformSphere => {
                let z = 1.0 - 2.0 * u[0];
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = 2.0 * PI * u[1];
                [r * phi.cos(), r * phi.sin(), z]
            }
            Self::CosineHemisphere => {
                let r = u[0].sqrt();
                let phi = 2.0 * PI * u[1];
                [r * phi.cos(), r * phi.sin(), (1.0 - u[0]).max(0.0).sqrt()]
            }
            Self::Cone { axis, cos_max } => {
                let z = 1.0 - u[0] * (1.0 - cos_max);
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = 2.0 * PI * u[1];
                let (t, b) = frame(axis);
                let (x, y) = (r * phi.cos(), r * phi.sin());
                [0, 1, 2].map(|i| x * t[i] + y * b[i] + z * axis[i])
            }
        }
    }

    /// The density at `x` (zero outside the support).
    pub fn pdf(&self, x: &Point) -> f64 {
        let in01 = |v: f64| (0.0..=1.0).contains(&v);
        match *self {
            Self::Uniform1 => f64::from(in01(x[0])),
            Self::Power1(k) if in01(x[0]) => (k + 1.0) * x[0].powf(k),
            Self::Falling1 if in01(x[0]) => 3.0 * (1.0 - x[0]).powi(2),
            Self::LeftHalf1 => 2.0 * f64::from((0.0..0.5).contains(&x[0])),
            Self::Uniform2 => f64::from(in01(x[0]) && in01(x[1])),
            Self::Bilinear2 if in01(x[0]) && in01(x[1]) => 4.0 * x[0] * x[1],
            Self::RightHalf2 => 2.0 * f64::from((0.5..=1.0).contains(&x[0]) && in01(x[1])),
            Self::UniformSphere => 0.25 / PI,
            Self::CosineHemisphere => x[2].max(0.0) / PI,
            Self::Cone { axis, cos_max } if dot(x, &axis) >= cos_max => {
                1.0 / (2.0 * PI * (1.0 - cos_max))
            }
            _ => 0.0,
        }
    }
}

fn dot(a: &Point, b: &Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Two unit vectors completing `n` to an orthonormal basis (Duff et al. 2017).
fn frame(n: Point) -> (Point, Point) {
    let sign = 1.0f64.copysign(n[2]);
    let a = -1.0 / (sign + n[2]);
    let b = n[0] * n[1] * a;
    (
        [1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]],
        [b, sign + n[1] * n[1] * a, -n[1]],
    )
}

/// A known-answer problem: integrand, truth, mixture.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Short name.
    pub name: &'static str,
    /// What it exercises.
    pub description: &'static str,
    /// The sampling components.
    pub components: Vec<Density>,
    /// Mixture weights (normalised by the layout).
    pub weights: Vec<f64>,
    /// The integrand.
    pub f: fn(&Point) -> Rgb,
    /// Its exact integral.
    pub truth: Rgb,
    /// Correlated function `g ≈ f`, its exact integral, and the technique correlated
    /// sampling uses with it.
    pub control: Option<Control>,
}

/// A correlated function for [`EstimatorKind::Correlated`](crate::EstimatorKind).
#[derive(Debug, Clone, Copy)]
pub struct Control {
    /// The function.
    pub g: fn(&Point) -> Rgb,
    /// Its exact integral.
    pub integral: Rgb,
    /// The single importance function to pair it with.
    pub technique: usize,
}

impl Problem {
    /// The layout of `samples` samples with the problem's weights.
    pub fn layout(&self, samples: usize) -> Result<MixtureLayout, EstimatorError> {
        Ok(MixtureLayout::new(&self.weights, samples)?)
    }

    /// Draws one estimate's samples (one stream of `rng` per estimate gives common random
    /// numbers) and hands each to `visit`; a random layout's components are picked with
    /// one more uniform number per sample.
    pub fn draw(&self, layout: &MixtureLayout, rng: &mut Rng, mut visit: impl FnMut(&Sample<'_>)) {
        let m = self.components.len().min(MAX_COMPONENTS);
        let mut pdfs = [0.0; MAX_COMPONENTS];
        for i in 0..layout.samples() {
            let technique = layout.technique(i, || rng.uniform());
            let u = [rng.uniform(), rng.uniform()];
            let x = self.components[technique].sample(u);
            for (p, c) in pdfs.iter_mut().zip(&self.components[..m]) {
                *p = c.pdf(&x);
            }
            let g = self.control.map_or([0.0; 3], |c| (c.g)(&x));
            visit(&Sample::new((self.f)(&x), technique, &pdfs[..m]).with_control(g));
        }
    }

    /// Feeds the same samples to every estimator and finishes them.
    pub fn estimate_all(
        &self,
        layout: &MixtureLayout,
        rng: &mut Rng,
        estimators: &mut [Estimator],
        out: &mut [Rgb],
    ) -> Result<(), EstimatorError> {
        self.draw(layout, rng, |s| {
            for e in estimators.iter_mut() {
                e.add(s);
            }
        });
        for (e, o) in estimators.iter_mut().zip(out) {
            *o = e.finish()?.value;
        }
        Ok(())
    }
}

/// Runs `reps` estimates of `problem` (estimate `r` from stream `r` of `seed`, every
/// estimator on the same samples), emptying the pools of the pooled estimators every
/// `pool` estimates (as over the camera samples of one pixel) and completing the estimates
/// of a [deferred](crate::EstimatorInfo::deferred) estimator with the slopes of their
/// complete pool; returns the statistics of each estimator. What the tests and
/// `ocv integrals` run.
pub fn run_pooled(
    problem: &Problem,
    layout: &MixtureLayout,
    estimators: &mut [Estimator],
    reps: u64,
    seed: u64,
    pool: u64,
) -> Result<Vec<Stats>, EstimatorError> {
    let pool = pool.max(1);
    let n = estimators.len();
    let mut stats = vec![Stats::default(); n];
    let mut out = vec![[0.0; 3]; n];
    let deferred: Vec<bool> = estimators
        .iter()
        .map(|e| e.kind().info().deferred)
        .collect();
    // Per deferred estimator, the pool's estimates so far: value and control deviations.
    let mut pending: Vec<Vec<(Rgb, Vec<f64>)>> = vec![Vec::new(); n];
    let flush = |estimators: &mut [Estimator],
                 pending: &mut [Vec<(Rgb, Vec<f64>)>],
                 stats: &mut [Stats]| {
        for ((e, p), s) in estimators.iter_mut().zip(pending.iter_mut()).zip(stats) {
            if p.is_empty() {
                continue;
            }
            let slopes = e.pool_slopes().to_vec();
            for (v, d) in p.drain(..) {
                s.add(crate::pooled::apply_slopes(v, &d, &slopes));
            }
        }
    };
    for r in 0..reps {
        if r % pool == 0 {
            flush(estimators, &mut pending, &mut stats);
            estimators.iter_mut().for_each(Estimator::reset_pool);
        }
        let mut rng = Rng::new(seed, r);
        problem.estimate_all(layout, &mut rng, estimators, &mut out)?;
        for (i, o) in out.iter().enumerate() {
            if deferred[i] {
                pending[i].push((*o, estimators[i].controls().to_vec()));
            } else {
                stats[i].add(*o);
            }
        }
    }
    flush(estimators, &mut pending, &mut stats);
    Ok(stats)
}

/// Running mean and variance (Welford) of estimates, per channel.
#[derive(Debug, Clone, Default)]
pub struct Stats {
    n: f64,
    mean: Rgb,
    m2: Rgb,
}

impl Stats {
    /// Adds one estimate.
    pub fn add(&mut self, v: Rgb) {
        self.n += 1.0;
        for c in 0..3 {
            let d = v[c] - self.mean[c];
            self.mean[c] += d / self.n;
            self.m2[c] += d * (v[c] - self.mean[c]);
        }
    }
    /// Number of estimates.
    pub fn count(&self) -> f64 {
        self.n
    }
    /// Mean of the estimates.
    pub fn mean(&self) -> Rgb {
        self.mean
    }
    /// Sample variance of one estimate.
    pub fn variance(&self) -> Rgb {
        self.m2.map(|m| m / (self.n - 1.0).max(1.0))
    }
    /// Standard error of the mean.
    pub fn std_error(&self) -> Rgb {
        self.variance().map(|v| (v / self.n.max(1.0)).sqrt())
    }
    /// Variance summed over the channels (one number to compare estimators by).
    pub fn total_variance(&self) -> f64 {
        self.variance().iter().sum()
    }
}

// Geometry of the two spherical lights of `sphere_two_lights`.
const L1_COS_MAX: f64 = 0.906_307_787_036_649_9; // cos 25°
const L2_COS_MAX: f64 = 0.990_268_068_741_570_3; // cos 8°
const L1_AXIS: Point = [0.5, 0.0, 0.866_025_403_784_438_6]; // 30° from z, azimuth 0
const L2_AXIS: Point = [-0.866_025_403_784_438_6, 0.0, 0.5]; // 60° from z, azimuth π
const L1_RADIANCE: Rgb = [4.0, 3.2, 0.8];
const L2_RADIANCE: Rgb = [1.0, 2.0, 12.0];

/// Unoccluded cosine-weighted light from both caps, divided by π (diffuse albedo 1).
fn two_lights_unoccluded(w: &Point) -> Rgb {
    let cos = w[2].max(0.0) / PI;
    let l1 = f64::from(dot(w, &L1_AXIS) >= L1_COS_MAX);
    let l2 = f64::from(dot(w, &L2_AXIS) >= L2_COS_MAX);
    [0, 1, 2].map(|c| cos * (l1 * L1_RADIANCE[c] + l2 * L2_RADIANCE[c]))
}

/// The same with the half of light 1 at y > 0 blocked by an occluder.
fn two_lights_occluded(w: &Point) -> Rgb {
    let cos = w[2].max(0.0) / PI;
    let l1 = f64::from(dot(w, &L1_AXIS) >= L1_COS_MAX && w[1] <= 0.0);
    let l2 = f64::from(dot(w, &L2_AXIS) >= L2_COS_MAX);
    [0, 1, 2].map(|c| cos * (l1 * L1_RADIANCE[c] + l2 * L2_RADIANCE[c]))
}

/// `∫_cap cos θ dω / π = sin²α cos β` for a cap of half-angle α whose axis is β from the
/// normal, entirely above the horizon.
fn cap_irradiance(cos_max: f64, axis: Point) -> f64 {
    (1.0 - cos_max * cos_max) * axis[2]
}

/// Every problem of the testbed.
pub fn problems() -> Vec<Problem> {
    let e1 = cap_irradiance(L1_COS_MAX, L1_AXIS);
    let e2 = cap_irradiance(L2_COS_MAX, L2_AXIS);
    vec![
        Problem {
            name: "interval-smooth",
            description: "smooth f on [0,1], uniform + linear components",
            components: vec![Density::Uniform1, Density::Power1(1.0)],
            weights: vec![0.5, 0.5],
            f: |x| {
                let x = x[0];
                [x * x + 0.1, x * x * x, if x > 0.25 { 2.0 * x } else { 0.0 }]
            },
            truth: [1.0 / 3.0 + 0.1, 0.25, 1.0 - 0.0625],
            control: Some(Control {
                g: |x| [x[0] * x[0], x[0] * x[0] * x[0], 2.0 * x[0]],
                integral: [1.0 / 3.0, 0.25, 1.0],
                technique: 0,
            }),
        },
        Problem {
            name: "interval-occluded",
            description: "f zero outside [0.6,0.9]; a component zero on half the domain, \
                          one poor everywhere",
            components: vec![
                Density::Uniform1,
                Density::LeftHalf1,
                Density::Power1(3.0),
                Density::Falling1,
            ],
            weights: vec![0.25, 0.25, 0.25, 0.25],
            f: |x| {
                let x = x[0];
                if (0.6..0.9).contains(&x) {
                    [5.0 * x, 2.5 * x, 1.0]
                } else {
                    [0.0; 3]
                }
            },
            truth: [1.125, 0.5625, 0.3],
            control: Some(Control {
                g: |x| [5.0 * x[0], 2.5 * x[0], 1.0],
                integral: [2.5, 1.25, 1.0],
                technique: 0,
            }),
        },
        Problem {
            name: "square-triangle",
            description: "f on the triangle x+y>1 of [0,1]²; a component zero on half",
            components: vec![Density::Uniform2, Density::Bilinear2, Density::RightHalf2],
            weights: vec![0.4, 0.3, 0.3],
            f: |p| {
                let (x, y) = (p[0], p[1]);
                let tri = f64::from(x + y > 1.0);
                [x * y * tri, tri, if x >= 0.5 { x } else { 0.0 }]
            },
            truth: [5.0 / 24.0, 0.5, 0.375],
            control: Some(Control {
                g: |p| [p[0] * p[1], 0.5, p[0] * 0.75],
                integral: [0.25, 0.5, 0.375],
                technique: 0,
            }),
        },
        Problem {
            name: "sphere-two-lights",
            description: "direct light on a diffuse surface from a large and a small spherical \
                          light, half of the large one occluded; BSDF, two light, defensive \
                          and a useless (downward) component",
            components: vec![
                Density::CosineHemisphere,
                Density::Cone {
                    axis: L1_AXIS,
                    cos_max: L1_COS_MAX,
                },
                Density::Cone {
                    axis: L2_AXIS,
                    cos_max: L2_COS_MAX,
                },
                Density::UniformSphere,
                Density::Cone {
                    axis: [0.0, 0.0, -1.0],
                    cos_max: 0.5,
                },
            ],
            weights: vec![0.4, 0.2, 0.2, 0.1, 0.1],
            f: two_lights_occluded,
            truth: [0, 1, 2].map(|c| 0.5 * e1 * L1_RADIANCE[c] + e2 * L2_RADIANCE[c]),
            control: Some(Control {
                g: two_lights_unoccluded,
                integral: [0, 1, 2].map(|c| e1 * L1_RADIANCE[c] + e2 * L2_RADIANCE[c]),
                technique: 0,
            }),
        },
    ]
}

/// The problem called `name`.
pub fn problem(name: &str) -> Option<Problem> {
    problems().into_iter().find(|p| p.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every density integrates to one and its samples land where it is positive.
    #[test]
    fn densities_integrate_to_one() {
        let mut rng = Rng::new(3, 0);
        for p in problems() {
            for (j, c) in p.components.iter().enumerate() {
                // Integrate pdf by uniform sampling of the domain.
                let sphere = matches!(
                    c,
                    Density::UniformSphere | Density::CosineHemisphere | Density::Cone { .. }
                );
                // Small cones on the sphere need more samples for the same precision.
                let n = if matches!(c, Density::Cone { .. }) {
                    16_000_000
                } else {
                    400_000
                };
                let (mut sum, mut sum2) = (0.0, 0.0);
                for _ in 0..n {
                    let u = [rng.uniform(), rng.uniform()];
                    let (x, inv_pdf) = if sphere {
                        (Density::UniformSphere.sample(u), 4.0 * PI)
                    } else {
                        ([u[0], u[1], 0.0], 1.0)
                    };
                    let v = c.pdf(&x) * inv_pdf;
                    sum += v;
                    sum2 += v * v;
                    let s = c.sample(u);
                    assert!(
                        c.pdf(&s) > 0.0,
                        "{} component {j} sampled {s:?} outside its support",
                        p.name
                    );
                }
                // Noise-aware: within 4 standard errors of 1, and the standard error small
                // enough (≤ 0.4%) that a density off by 2% would fail.
                let mean = sum / n as f64;
                let se = ((sum2 / n as f64 - mean * mean).max(0.0) / n as f64).sqrt();
                assert!(
                    se <= 4e-3,
                    "{} component {j}: standard error {se} too large to test ∫p = 1",
                    p.name
                );
                assert!(
                    (mean - 1.0).abs() <= 4.0 * se + 1e-9,
                    "{} component {j}: ∫p = {mean} ± {se}",
                    p.name
                );
            }
        }
    }
}

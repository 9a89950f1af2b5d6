//! One irradiance record (Ward, Rubinstein, Clear 1988) and Ward's interpolation weight;
//! its gradients (Ward & Heckbert 1992) from a stratified cosine-weighted hemisphere.

use std::f64::consts::PI;

use crate::math::{Color, Vec3};

/// A cached irradiance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// Position.
    pub p: Vec3,
    /// Normal (the side the irradiance arrives on).
    pub n: Vec3,
    /// Irradiance over π: the radiance a white Lambertian surface reflects there.
    pub e: Color,
    /// Ward's R_i: the harmonic mean distance of the hemisphere's rays, clamped so that
    /// the region of influence, `a · R_i` on the record's plane, spans between the minimum
    /// and maximum pixel spacing.
    pub r: f64,
    /// Rotational gradient of `e` per channel (zero without gradients).
    pub rot: [Vec3; 3],
    /// Translational gradient of `e` per channel (zero without gradients).
    pub trans: [Vec3; 3],
}

impl Record {
    /// Ward's weight `w = 1 / ε` with `ε = |p − p_i| / R_i + √(1 − n·n_i)`, of this
    /// record at `p` with normal `n`, when it exceeds `1 / a` (ε < a) and the record is not in front of `p`
    /// (Ward's `d_i < 0` test, with a tolerance of 1% of the region); `None` otherwise.
    #[inline]
    pub fn weight(&self, p: Vec3, n: Vec3, a: f64) -> Option<f64> {
        let d = p - self.p;
        let cos = n.dot(self.n);
        if cos <= 0.0 {
            return None;
        }
        if d.dot((n + self.n) * 0.5) < -0.01 * a * self.r {
            return None;
        }
        let err = d.length() / self.r + (1.0 - cos).max(0.0).sqrt();
        (err < a).then(|| 1.0 / err.max(1e-9))
    }

    /// The record's irradiance over π extrapolated to `p`, `n` with its gradients.
    #[inline]
    pub fn value_at(&self, p: Vec3, n: Vec3) -> Color {
        let (rot, d) = (self.n.cross(n), p - self.p);
        self.e
            + Color::new(
                rot.dot(self.rot[0]) + d.dot(self.trans[0]),
                rot.dot(self.rot[1]) + d.dot(self.trans[1]),
                rot.dot(self.rot[2]) + d.dot(self.trans[2]),
            )
    }

    /// The radius of the region where the weight can exceed `1 / a`.
    pub fn extent(&self, a: f64) -> f64 {
        a * self.r
    }
}

/// The stratification of a record's indirect rays: `m` strata in θ (equal in sin²θ, so
/// equal cosine-weighted measure) by `n` in φ, as Ward & Heckbert's gradients need.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Strata {
    /// Strata in θ.
    pub m: usize,
    /// Strata in φ.
    pub n: usize,
}

impl Strata {
    /// About `count` strata with `n ≈ π m` (Ward & Heckbert's proportions).
    pub fn new(count: usize) -> Self {
        let m = ((count as f64 / PI).sqrt().round() as usize).max(1);
        Self {
            m,
            n: count.div_ceil(m).max(1),
        }
    }

    /// Rays in all.
    pub fn count(&self) -> usize {
        self.m * self.n
    }

    /// The local direction of stratum `(j, k)` at jitter `u` (cosine-weighted).
    pub fn direction(&self, j: usize, k: usize, u: [f64; 2]) -> Vec3 {
        let sin2 = (j as f64 + u[0]) / self.m as f64;
        let phi = 2.0 * PI * (k as f64 + u[1]) / self.n as f64;
        let (s, c) = (sin2.sqrt(), (1.0 - sin2).max(0.0).sqrt());
        Vec3::new(s * phi.cos(), s * phi.sin(), c)
    }
}

/// What one stratified ray of a record saw: the radiance arriving (emitted plus
/// reflected), the distance to what it hit (∞ when nothing) and its local direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Radiance arriving along the ray.
    pub l: Color,
    /// Distance to the hit.
    pub dist: f64,
    /// Local direction (z = normal).
    pub w: Vec3,
}

/// Ward & Heckbert's (1992) rotational and translational gradients of the irradiance
/// over π, per channel and in the record's local frame, from the `m × n` rays of
/// `strata` (`rays[j * n + k]`, the irradiance estimate being `π/(mn) Σ L`). Hit
/// distances below `min_dist` count as `min_dist`: the 1 / r of the translational
/// gradient lets one ray grazing nearby geometry dominate (measured: gradients of 10^12 in
/// the Cornell box without it).
pub fn gradients(strata: Strata, rays: &[Ray], min_dist: f64) -> ([Vec3; 3], [Vec3; 3]) {
    let (m, n) = (strata.m, strata.n);
    let at = |j: usize, k: usize| &rays[j * n + k];
    let mut rot = [Vec3::ZERO; 3];
    let mut trans = [Vec3::ZERO; 3];
    let cos_minus = |j: usize| (1.0 - j as f64 / m as f64).max(0.0).sqrt();
    let sin_at = |j: usize| (j as f64 / m as f64).min(1.0).sqrt();
    for k in 0..n {
        let phi = 2.0 * PI * (k as f64 + 0.5) / n as f64;
        let phi_minus = 2.0 * PI * k as f64 / n as f64;
        let u_k = Vec3::new(phi.cos(), phi.sin(), 0.0);
        let v_k = Vec3::new(-phi.sin(), phi.cos(), 0.0);
        let v_minus = Vec3::new(-phi_minus.sin(), phi_minus.cos(), 0.0);
        let kp = (k + n - 1) % n;
        for j in 0..m {
            let r = at(j, k);
            // tan θ at the stratum's centre (sin²θ = (j + ½) / m), as Ward & Heckbert:
            // the jittered sample's tan θ has no bound at the horizon.
            let s2 = (j as f64 + 0.5) / m as f64;
            let tan = (s2 / (1.0 - s2)).sqrt();
            for c in 0..3 {
                // Rotational, for E(n) = E_i + (n_i × n)·∇_r: turning n about a tangent
                // axis v changes cos θ by (v × n)·ω, so ∇_r = (π / mn) Σ_k v_k Σ_j tan θ_jk
                // L_jk (Ward & Heckbert's −tan goes with n × n_i).
                rot[c] += v_k * (tan * r.l[c] * PI / (m * n) as f64);
            }
            // Translational, φ-direction term: across the boundary with stratum k − 1.
            // Moving by δ across it shifts the boundary by δ / (r sin θ) in φ; over the
            // stratum's θ range that sweeps the projected solid angle
            // ∫ cos θ sin θ dθ / (r sin θ) = (sin θ_j+ − sin θ_j−) / r. (Ward & Heckbert
            // write (cos θ_j− − cos θ_j+) / (sin θ_jk r), which drops the projection's
            // cosine; measured against a closed form it overestimates, by about 17% on a
            // plane under a rectangle light.)
            let cm = cos_minus(j);
            let (sm, sp) = (sin_at(j), sin_at(j + 1));
            let dist = r.dist.min(at(j, kp).dist).max(min_dist);
            if dist.is_finite() && n > 1 {
                let f = (sp - sm) / dist;
                for c in 0..3 {
                    trans[c] += v_minus * (f * (r.l[c] - at(j, kp).l[c]));
                }
            }
            // θ-direction term: across the boundary with stratum j − 1.
            if j > 0 {
                let dist = r.dist.min(at(j - 1, k).dist).max(min_dist);
                if dist.is_finite() {
                    let f = 2.0 * PI / n as f64 * sm * cm * cm / dist;
                    for c in 0..3 {
                        trans[c] += u_k * (f * (r.l[c] - at(j - 1, k).l[c]));
                    }
                }
            }
        }
    }
    // The record stores irradiance over π.
    (rot.map(|g| g / PI), trans.map(|g| g / PI))
}

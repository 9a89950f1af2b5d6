//! Helpers of the renderer's statistical tests: a chi-square test of a direction sampler
//! against its density, and scene construction from XML text.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "test code: a failure is a test failure"
)]
#![allow(dead_code)]

use std::f64::consts::PI;
use std::path::Path;

use ocv_estimators::testbed::Rng;
use ocv_render::math::Vec3;
use ocv_render::scene::{load_str, LoadOptions, Scene};

/// Loads a scene from XML text (relative paths resolve against this crate's directory).
pub fn scene(xml: &str) -> Scene {
    match load_str(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("test.xml")
            .as_path(),
        xml,
        &LoadOptions::default(),
    ) {
        Ok(s) => s,
        Err(e) => panic!("test scene failed to load:\n{e}"),
    }
}

/// Direction on the sphere from (z, φ).
pub fn dir(z: f64, phi: f64) -> Vec3 {
    let r = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Upper-tail probability of a chi-square statistic with `dof` degrees of freedom
/// (Wilson–Hilferty normal approximation).
pub fn chi2_p_value(chi2: f64, dof: f64) -> f64 {
    let k = dof.max(1.0);
    let z = ((chi2 / k).powf(1.0 / 3.0) - (1.0 - 2.0 / (9.0 * k))) / (2.0 / (9.0 * k)).sqrt();
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

fn erfc(x: f64) -> f64 {
    1.0 - ocv_render::math::erf(x)
}

/// Result of a chi-square test.
#[derive(Debug)]
pub struct Chi2 {
    /// The statistic.
    pub chi2: f64,
    /// Degrees of freedom after pooling.
    pub dof: usize,
    /// Upper-tail probability.
    pub p: f64,
    /// Samples that were `None` (failed draws).
    pub failed: usize,
    /// Σ of the density over the sphere (≈ 1 − failure probability).
    pub integral: f64,
}

/// Chi-square test of `sample` (a direction or a failed draw) against `pdf` on a (θ, φ)
/// grid (fine near the poles, where glossy lobes live); cells with expected count < 5 are
/// pooled. Each cell's expected count integrates `pdf` on a `sub × sub` midpoint grid
/// (densities with sharp edges, such as lights, need a finer one).
pub fn chi2_test(
    n: usize,
    seed: u64,
    sub: usize,
    mut sample: impl FnMut([f64; 2], f64) -> Option<Vec3>,
    pdf: impl Fn(Vec3) -> f64,
) -> Chi2 {
    let (nz, nphi) = (32usize, 32usize);
    let mut observed = vec![0f64; nz * nphi];
    let mut rng = Rng::new(seed, 0);
    let mut failed = 0;
    for _ in 0..n {
        let u = [rng.uniform(), rng.uniform()];
        match sample(u, rng.uniform()) {
            Some(d) => {
                let theta = d.z.clamp(-1.0, 1.0).acos();
                let phi = d.y.atan2(d.x).rem_euclid(2.0 * PI);
                let iz = ((theta / PI * nz as f64) as usize).min(nz - 1);
                let ip = ((phi / (2.0 * PI) * nphi as f64) as usize).min(nphi - 1);
                observed[iz * nphi + ip] += 1.0;
            }
            None => failed += 1,
        }
    }
    let (dtheta, dphi) = (PI / nz as f64, 2.0 * PI / nphi as f64);
    let mut expected = vec![0f64; nz * nphi];
    let mut integral = 0.0;
    for iz in 0..nz {
        for ip in 0..nphi {
            let mut s = 0.0;
            for a in 0..sub {
                for b in 0..sub {
                    let theta = (iz as f64 + (a as f64 + 0.5) / sub as f64) * dtheta;
                    let phi = (ip as f64 + (b as f64 + 0.5) / sub as f64) * dphi;
                    s += pdf(dir(theta.cos(), phi)) * theta.sin();
                }
            }
            let cell = s / (sub * sub) as f64 * dtheta * dphi;
            integral += cell;
            expected[iz * nphi + ip] = cell * n as f64;
        }
    }
    // Pool small cells (sorted by expectation) until each pooled bin expects ≥ 5.
    let mut order: Vec<usize> = (0..expected.len()).collect();
    order.sort_by(|a, b| expected[*a].total_cmp(&expected[*b]));
    let (mut chi2, mut dof) = (0.0, 0usize);
    let (mut pool_e, mut pool_o) = (0.0, 0.0);
    for i in order {
        if expected[i] < 5.0 {
            pool_e += expected[i];
            pool_o += observed[i];
            if pool_e >= 5.0 {
                chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
                dof += 1;
                pool_e = 0.0;
                pool_o = 0.0;
            }
        } else {
            chi2 += (observed[i] - expected[i]).powi(2) / expected[i];
            dof += 1;
        }
    }
    if pool_e > 0.0 {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e.max(1e-9);
        dof += 1;
    }
    // Failed draws form one more bin against the missing mass (for samplers that may
    // fail, as BSDFs do below the horizon; lights must never fail, checked by the caller).
    let missing = (1.0 - integral).max(0.0) * n as f64;
    if missing >= 5.0 && failed > 0 {
        chi2 += (failed as f64 - missing).powi(2) / missing;
        dof += 1;
    }
    let p = chi2_p_value(chi2, dof.saturating_sub(1) as f64);
    Chi2 {
        chi2,
        dof,
        p,
        failed,
        integral,
    }
}

//! Fresnel reflectance of conductors (complex index of refraction `eta + i k`).

use crate::math::Color;

/// Unpolarised reflectance of a conductor at incidence cosine `cos_i` (≥ 0), per channel
/// (the exact formula, as in Mitsuba 3's `fresnel_conductor`).
pub fn conductor(cos_i: f64, eta: Color, k: Color) -> Color {
    let c = cos_i.clamp(0.0, 1.0);
    let (c2, s2) = (c * c, 1.0 - c * c);
    eta.zip(k, |eta, k| {
        let (eta2, k2) = (eta * eta, k * k);
        let t0 = eta2 - k2 - s2;
        let a2pb2 = (t0 * t0 + 4.0 * eta2 * k2).max(0.0).sqrt();
        let a = (0.5 * (a2pb2 + t0)).max(0.0).sqrt();
        let t1 = a2pb2 + c2;
        let t2 = 2.0 * a * c;
        let rs = (t1 - t2) / (t1 + t2);
        let t3 = c2 * a2pb2 + s2 * s2;
        let t4 = t2 * s2;
        let rp = rs * (t3 - t4) / (t3 + t4);
        let r = 0.5 * (rp + rs);
        if r.is_finite() {
            r.clamp(0.0, 1.0)
        } else {
            1.0
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits() {
        // Normal incidence: ((n−1)² + k²) / ((n+1)² + k²).
        let (n, k) = (0.2, 3.0);
        let r0 = ((n - 1.0f64).powi(2) + k * k) / ((n + 1.0f64).powi(2) + k * k);
        let r = conductor(1.0, Color::splat(n), Color::splat(k));
        assert!((r.r - r0).abs() < 1e-12);
        // Grazing: total reflection.
        assert!((conductor(0.0, Color::splat(n), Color::splat(k)).r - 1.0).abs() < 1e-9);
    }
}

//! Fresnel reflectance of conductors (complex index of refraction `eta + i k`).

use crate::math::{Color, Vec3};
use crate::scene::load::Loader;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult};
use crate::texture::Texture;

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

/// Unpolarised reflectance of a smooth dielectric interface with relative index `eta`
/// (interior / exterior) for incidence cosine `cos_i` (negative: from inside).
pub fn dielectric(cos_i: f64, eta: f64) -> f64 {
    let (c, eta) = if cos_i >= 0.0 {
        (cos_i.min(1.0), eta)
    } else {
        ((-cos_i).min(1.0), 1.0 / eta)
    };
    let sin2_t = (1.0 - c * c) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (c - eta * cos_t) / (c + eta * cos_t);
    let rp = (eta * c - cos_t) / (eta * c + cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// Diffuse (hemispherically averaged) Fresnel reflectance of a dielectric with relative
/// index `eta`, from the published fits Mitsuba 3 also uses: Egan & Hilgeman (1973) for
/// `eta < 1`, d'Eon & Irving (2011) otherwise.
pub fn diffuse_reflectance(eta: f64) -> f64 {
    if eta < 1.0 {
        -1.4399 * eta * eta + 0.7099 * eta + 0.6681 + 0.0636 / eta
    } else {
        let x = 1.0 / eta;
        0.919_317
            + x * (-3.4793 + x * (6.753_35 + x * (-7.809_89 + x * (4.985_54 + x * -1.368_81))))
    }
}

/// Named indices of refraction accepted for `int_ior` / `ext_ior` (Mitsuba's table).
pub const NAMED_IOR: &[(&str, f64)] = &[
    ("vacuum", 1.0),
    ("helium", 1.000_036),
    ("hydrogen", 1.000_132),
    ("air", 1.000_277),
    ("carbon dioxide", 1.000_45),
    ("water", 1.333),
    ("acetone", 1.36),
    ("ethanol", 1.361),
    ("carbon tetrachloride", 1.461),
    ("glycerol", 1.4729),
    ("benzene", 1.501),
    ("silicone oil", 1.520_45),
    ("bromine", 1.661),
    ("water ice", 1.31),
    ("fused quartz", 1.458),
    ("pyrex", 1.47),
    ("acrylic glass", 1.49),
    ("polypropylene", 1.49),
    ("bk7", 1.5046),
    ("sodium chloride", 1.544),
    ("amber", 1.55),
    ("pet", 1.575),
    ("diamond", 2.419),
];

/// An index of refraction given as a number or as one of Mitsuba's material names.
pub(crate) fn ior_value(p: &mut Props<'_>, name: &str, default: f64) -> SceneResult<f64> {
    let Some(n) = p.get(name) else {
        return Ok(default);
    };
    let v = n.required("value")?;
    let value = match n.tag.as_str() {
        "string" => NAMED_IOR
            .iter()
            .find(|(k, _)| *k == v.value)
            .map(|(_, x)| *x)
            .ok_or_else(|| {
                let names: Vec<&str> = NAMED_IOR.iter().map(|(k, _)| *k).collect();
                SceneError::at(
                    &v.loc,
                    format!("unknown index of refraction \"{}\"", v.value),
                )
                .hint(format!("give a number or one of: {}", names.join(", ")))
            })?,
        "float" | "integer" | "cli" => v.value.trim().parse::<f64>().map_err(|_| {
            SceneError::at(&v.loc, format!("\"{}\" is not a number ({name})", v.value))
        })?,
        other => {
            return Err(SceneError::at(
                &n.loc,
                format!("{name} is <{other}>, expected <float> or <string>"),
            ))
        }
    };
    if !(value > 0.0 && value.is_finite()) {
        return Err(SceneError::at(
            &v.loc,
            format!("{name} must be a positive number, got {value}"),
        ));
    }
    Ok(value)
}

/// `int_ior / ext_ior` with Mitsuba's dielectric defaults (`bk7` inside, `air` outside),
/// each a number or a material name: what every dielectric plugin reads.
pub(crate) fn relative_ior(p: &mut Props<'_>) -> SceneResult<f64> {
    Ok(ior_value(p, "int_ior", 1.5046)? / ior_value(p, "ext_ior", 1.000_277)?)
}

/// The dielectric plugins' `specular_reflectance` and `specular_transmittance` (both 1).
pub(crate) fn specular_tints<'a>(
    l: &mut Loader<'a>,
    p: &mut Props<'a>,
) -> SceneResult<(Texture, Texture)> {
    Ok((
        l.texture(p, "specular_reflectance", Color::ONE)?,
        l.texture(p, "specular_transmittance", Color::ONE)?,
    ))
}

/// The mirror direction of `wo` about the shading normal (local frame).
pub(crate) fn mirror(wo: Vec3) -> Vec3 {
    Vec3::new(-wo.x, -wo.y, wo.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dielectric_limits_and_diffuse_average() {
        // Normal incidence ((n−1)/(n+1))², grazing 1, total internal reflection from inside.
        assert!((dielectric(1.0, 1.5) - 0.04).abs() < 1e-12);
        assert!((dielectric(1e-9, 1.5) - 1.0).abs() < 1e-6);
        assert_eq!(dielectric(-0.1, 1.5), 1.0);
        // The fits agree with the numerical hemispherical average 2∫F cosθ sinθ dθ.
        for eta in [1.0 / 1.5, 1.33, 1.5, 2.0] {
            let n = 200_000;
            let mut s = 0.0;
            for i in 0..n {
                let c = (i as f64 + 0.5) / n as f64; // cos θ uniform: ∫ 2 F c dc
                s += 2.0 * dielectric(c, eta) * c / n as f64;
            }
            assert!(
                (diffuse_reflectance(eta) - s).abs() < 0.006 * s.max(0.05),
                "eta {eta}: fit {} vs {s}",
                diffuse_reflectance(eta)
            );
        }
    }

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

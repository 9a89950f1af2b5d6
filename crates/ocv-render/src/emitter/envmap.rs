//! `envmap`: an environment light from a latitude-longitude image (Mitsuba 3's `envmap`),
//! importance sampled by luminance × sin θ, with the exact density of every direction so
//! that it is a mixture component like any other light in `dms`.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `filename` | string: an EXR or Radiance HDR (linear), or PNG or JPEG (sRGB, linearised) lat-long image | required |
//! | `scale` | float: multiplies the radiance | 1 |
//! | `to_world` | transform: the map's orientation, a rotation (its +y is the image's top) | identity |
//!
//! Lookups follow Mitsuba 3.9: a world direction is taken to the map's frame by the inverse
//! of `to_world`, then `u = atan2(x, −z) / 2π` (periodic, texel centres at `(i + ½) / W`)
//! and `v = acos(y) / π` (row 0 at `v = 0`, row H−1 at `v = 1`, clamped); the radiance is
//! the bilinear interpolation of the linear RGB pixels, times `scale`.
//!
//! Sampling: the map is cut into the W × (H−1) cells between neighbouring texel centres
//! (the cells of the bilinear interpolation); a cell is chosen with probability ∝ the mean
//! luminance of its four corners × sin θ at its centre, then a point uniform in (u, v)
//! within it. The solid-angle density is `p_uv / (2π² sin θ)`. A cell whose corners are
//! all black has density 0 and radiance 0 everywhere inside: no direction with radiance
//! is missed. (Mitsuba samples a bilinear-interpolated luminance instead; the images
//! agree, the noise differs a little.)
//!
//! ```xml
//! <emitter type="envmap"><string name="filename" value="sky.exr"/><float name="scale" value="2"/></emitter>
//! ```

use std::f64::consts::PI;

use super::{DirectionSample, Emitter};
use crate::bitmap::Bitmap;
use crate::math::{Color, Vec3};
use crate::sampling::sample_discrete;
use crate::scene::props::Props;
use crate::scene::{SceneError, SceneResult, RESOURCE_HINT};

/// Environment map.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvmapLight {
    /// The map's x, y and z axes in the world (orthonormal).
    pub axes: [Vec3; 3],
    /// Width and height in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Linear RGB pixels × `scale`, row 0 on top.
    pub data: Vec<Color>,
    /// Cumulative cell weights, row-major over `width × (height − 1)` cells.
    cdf: Vec<f64>,
    /// The pixels' mean weighted by sin θ (about the mean radiance over the sphere).
    pub mean: Color,
}

/// `envmap`: `filename`, `scale`, `to_world`.
pub fn from_props(p: &mut Props<'_>) -> SceneResult<Emitter> {
    let (file, fnode) = p.string("filename")?.ok_or_else(|| {
        SceneError::at(&p.node().loc, "an envmap needs a \"filename\" string")
            .hint("<string name=\"filename\" value=\"sky.exr\"/>")
    })?;
    let loc = fnode.attr("value").map_or(&fnode.loc, |a| &a.loc).clone();
    let path = fnode.loc.dir().join(file);
    let (width, height, data) = Bitmap::read(&path, false).map_err(|e| {
        SceneError::at(&loc, e).hint(format!(
            "{RESOURCE_HINT}; an envmap is an EXR, HDR, PNG or JPEG image"
        ))
    })?;
    if width < 1 || height < 2 {
        return Err(SceneError::at(
            &loc,
            format!(
                "{} is {width}×{height}: an envmap needs at least one column and two rows",
                path.display()
            ),
        ));
    }
    if let Some(bad) = data.iter().position(|c| !c.is_finite()) {
        return Err(SceneError::at(
            &loc,
            format!(
                "{} has a non-finite pixel at ({}, {})",
                path.display(),
                bad % width,
                bad / width
            ),
        )
        .hint("an environment's radiance must be finite"));
    }
    let scale = p.float("scale", 1.0)?;
    if !(scale >= 0.0 && scale.is_finite()) {
        return Err(SceneError::at(
            &p.node().loc,
            format!("scale must be a finite number ≥ 0, got {scale}"),
        ));
    }
    let to_world = p.transform("to_world")?;
    let axes = [0, 1, 2].map(|k| {
        let mut e = [0.0; 3];
        e[k] = 1.0;
        to_world.vector(Vec3::new(e[0], e[1], e[2]))
    });
    let orthonormal = (0..3)
        .all(|a| (0..3).all(|b| (axes[a].dot(axes[b]) - f64::from(u8::from(a == b))).abs() < 1e-6));
    if !orthonormal {
        return Err(SceneError::at(
            &p.node().loc,
            "an envmap's to_world must be a rotation (no scale or shear)",
        )
        .hint(
            "a scaled or sheared map would change the density of directions; remove the <scale>",
        ));
    }
    Ok(Emitter::Envmap(EnvmapLight::new(
        axes,
        width,
        height,
        data.into_iter().map(|c| c * scale).collect(),
    )))
}

impl EnvmapLight {
    /// A map from linear RGB pixels (`width × height`, `height ≥ 2`, row 0 on top).
    pub fn new(axes: [Vec3; 3], width: usize, height: usize, data: Vec<Color>) -> Self {
        let cells_y = height - 1;
        let mut cdf = Vec::with_capacity(width * cells_y);
        let mut acc = 0.0;
        for j in 0..cells_y {
            let sin = (PI * (j as f64 + 0.5) / cells_y as f64).sin();
            for i in 0..width {
                let i1 = (i + 1) % width;
                let lum = |x: usize, y: usize| data[y * width + x].luminance().max(0.0);
                let mean = 0.25 * (lum(i, j) + lum(i1, j) + lum(i, j + 1) + lum(i1, j + 1));
                acc += mean * sin;
                cdf.push(acc);
            }
        }
        let (mut sum, mut norm) = (Color::ZERO, 0.0);
        for y in 0..height {
            let sin = (PI * y as f64 / (height - 1) as f64).sin();
            for x in 0..width {
                sum += data[y * width + x] * sin;
            }
            norm += sin * width as f64;
        }
        let mean = if norm > 0.0 { sum / norm } else { Color::ZERO };
        Self {
            axes,
            width,
            height,
            data,
            cdf,
            mean,
        }
    }

    fn to_local(&self, d: Vec3) -> Vec3 {
        let [ax, ay, az] = self.axes;
        Vec3::new(d.dot(ax), d.dot(ay), d.dot(az)).normalize()
    }

    fn texel(&self, x: usize, y: usize) -> Color {
        self.data[y * self.width + x]
    }

    /// (u, v) of the map-frame unit direction `v`.
    fn uv(v: Vec3) -> [f64; 2] {
        [
            v.x.atan2(-v.z) / (2.0 * PI),
            v.y.clamp(-1.0, 1.0).acos() / PI,
        ]
    }

    /// The cell holding `uv` and the bilinear weights of its far corners.
    fn cell(&self, uv: [f64; 2]) -> (usize, usize, f64, f64) {
        let w = self.width as f64;
        // Texel centres at (i + ½)/W: continuous column uv·W − ½, periodic.
        let x = (uv[0] - uv[0].floor()) * w - 0.5;
        let x = x.rem_euclid(w);
        let i = (x.floor() as usize).min(self.width - 1);
        let cells_y = (self.height - 1) as f64;
        let y = uv[1].clamp(0.0, 1.0) * cells_y;
        let j = (y.floor() as usize).min(self.height - 2);
        (i, j, x - i as f64, y - j as f64)
    }

    /// Radiance arriving along the world direction `d` (from the environment towards
    /// the scene: `d` points away from the viewer, out to the map).
    pub fn radiance(&self, d: Vec3) -> Color {
        let v = self.to_local(d);
        let (i, j, fx, fy) = self.cell(Self::uv(v));
        let i1 = (i + 1) % self.width;
        let top = self.texel(i, j) * (1.0 - fx) + self.texel(i1, j) * fx;
        let bottom = self.texel(i, j + 1) * (1.0 - fx) + self.texel(i1, j + 1) * fx;
        top * (1.0 - fy) + bottom * fy
    }

    /// Solid-angle density of `sample_direction` at `d`.
    pub fn pdf(&self, d: Vec3) -> f64 {
        let total = self.cdf.last().copied().unwrap_or(0.0);
        if !(total > 0.0) {
            return 0.0;
        }
        let v = self.to_local(d);
        let sin = (1.0 - v.y * v.y).max(0.0).sqrt();
        if sin == 0.0 {
            return 0.0;
        }
        let (i, j, _, _) = self.cell(Self::uv(v));
        let k = j * self.width + i;
        let weight = self.cdf[k] - if k == 0 { 0.0 } else { self.cdf[k - 1] };
        let cells = (self.width * (self.height - 1)) as f64;
        weight / total * cells / (2.0 * PI * PI * sin)
    }

    pub(crate) fn sample_direction(&self, u: [f64; 2]) -> Option<DirectionSample> {
        let total = self.cdf.last().copied().unwrap_or(0.0);
        if !(total > 0.0) {
            return None;
        }
        let (k, rest) = sample_discrete(&self.cdf, u[0]);
        let (i, j) = (k % self.width, k / self.width);
        let uu = (i as f64 + 0.5 + rest) / self.width as f64;
        let vv = (j as f64 + u[1]) / (self.height - 1) as f64;
        let (theta, phi) = (vv * PI, uu * 2.0 * PI);
        let (sin_t, cos_t) = theta.sin_cos();
        let (sin_p, cos_p) = phi.sin_cos();
        let local = Vec3::new(sin_p * sin_t, cos_t, -cos_p * sin_t);
        let [ax, ay, az] = self.axes;
        let d = (ax * local.x + ay * local.y + az * local.z).normalize();
        let pdf = self.pdf(d);
        if !(pdf > 0.0) {
            return None;
        }
        let weight = self.radiance(d) / pdf;
        weight.is_finite().then_some(DirectionSample {
            d,
            dist: f64::INFINITY,
            p: d * f64::INFINITY,
            n: Vec3::ZERO,
            pdf,
            weight,
            delta: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const AXES: [Vec3; 3] = [
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
    ];

    fn dir(u: f64, v: f64) -> Vec3 {
        let (t, p) = (v * PI, u * 2.0 * PI);
        Vec3::new(p.sin() * t.sin(), t.cos(), -p.cos() * t.sin())
    }

    #[test]
    fn lookups_hit_texel_centres_and_wrap_in_phi() {
        let (w, h) = (4, 5);
        let data: Vec<Color> = (0..w * h).map(|k| Color::splat(k as f64 + 1.0)).collect();
        let m = EnvmapLight::new(AXES, w, h, data);
        // Texel (i, j) sits at u = (i + ½)/W, v = j/(H − 1) (the poles, rows 0 and H − 1,
        // are single directions whose u is arbitrary).
        for j in 1..h - 1 {
            for i in 0..w {
                let got = m.radiance(dir((i as f64 + 0.5) / w as f64, j as f64 / (h - 1) as f64));
                let want = (j * w + i) as f64 + 1.0;
                assert!(
                    (got.r - want).abs() < 1e-9,
                    "({i}, {j}): {} vs {want}",
                    got.r
                );
            }
        }
        // u = 0 lies halfway between the last and the first column of a row (periodic):
        // row 2 holds 9..12.
        let got = m.radiance(dir(0.0, 0.5)).r;
        assert!((got - 0.5 * (12.0 + 9.0)).abs() < 1e-9, "{got}");
        // Halfway between rows 1 and 2 at column 1: (6 + 10) / 2.
        let got = m.radiance(dir(1.5 / 4.0, 0.375)).r;
        assert!((got - 0.5 * (6.0 + 10.0)).abs() < 1e-9, "{got}");
    }

    #[test]
    fn sampled_density_is_the_reported_density_and_black_cells_are_never_drawn() {
        // A map that is black but for one texel: only the four cells around it are drawn.
        let (w, h) = (8, 5);
        let mut data = vec![Color::ZERO; w * h];
        data[2 * w + 3] = Color::splat(10.0);
        let m = EnvmapLight::new(AXES, w, h, data);
        let mut n = 0;
        for a in 0..64 {
            for b in 0..64 {
                let u = [(a as f64 + 0.5) / 64.0, (b as f64 + 0.5) / 64.0];
                let s = m.sample_direction(u).unwrap();
                assert!((s.pdf - m.pdf(s.d)).abs() <= 1e-9 * s.pdf);
                assert!(!m.radiance(s.d).is_black() || s.weight.is_black());
                n += usize::from(s.weight.r > 0.0);
            }
        }
        assert!(n > 4000, "{n}");
        // A direction far from the texel has zero density and zero radiance.
        assert_eq!(m.pdf(dir(0.9, 0.9)), 0.0);
        assert!(m.radiance(dir(0.9, 0.9)).is_black());
        // An all-black map samples nothing.
        let black = EnvmapLight::new(AXES, w, h, vec![Color::ZERO; w * h]);
        assert!(black.sample_direction([0.3, 0.7]).is_none());
    }
}

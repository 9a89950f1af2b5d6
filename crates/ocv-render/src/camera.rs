//! `perspective` sensor, in Mitsuba 3's convention: the camera looks along +z of its
//! `to_world` frame, +y up, and image x grows towards camera −x.
//!
//! | parameter | type | default |
//! |---|---|---|
//! | `fov` | float (degrees) | — (or `focal_length`) |
//! | `focal_length` | string `<x>mm` of a 36 × 24 mm film, along the diagonal; used when `fov` is absent | `50mm` |
//! | `fov_axis` | `x`, `y`, `diagonal`, `smaller`, `larger` | `x` |
//! | `to_world` | transform | identity |
//! | `near_clip`, `far_clip` | float | 0.01, 10000 |
//! | `focus_distance` | float, accepted and ignored (a pinhole is in focus everywhere; Mitsuba's projective cameras read it) | — |

use crate::math::{Ray, Transform, Vec3};

/// A pinhole camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Perspective {
    /// Camera → world.
    pub to_world: Transform,
    /// `tan(fov_x / 2)`.
    pub tan_x: f64,
    /// `tan(fov_y / 2)`.
    pub tan_y: f64,
    /// Near clip distance.
    pub near: f64,
    /// Far clip distance.
    pub far: f64,
    /// Horizontal field of view in degrees (for display).
    pub fov_x: f64,
}

/// Which image axis `fov` refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FovAxis {
    /// Width.
    X,
    /// Height.
    Y,
    /// Diagonal.
    Diagonal,
    /// The smaller side.
    Smaller,
    /// The larger side.
    Larger,
}

impl Perspective {
    /// A camera with field of view `fov` degrees along `axis`, for a `width × height` film.
    pub fn new(
        to_world: Transform,
        fov: f64,
        axis: FovAxis,
        width: u32,
        height: u32,
        near: f64,
        far: f64,
    ) -> Self {
        let aspect = f64::from(width) / f64::from(height);
        let t = (0.5 * fov).to_radians().tan();
        let tan_x = match axis {
            FovAxis::X => t,
            FovAxis::Y => t * aspect,
            FovAxis::Diagonal => t * aspect / (1.0 + aspect * aspect).sqrt(),
            FovAxis::Smaller => {
                if aspect > 1.0 {
                    t * aspect
                } else {
                    t
                }
            }
            FovAxis::Larger => {
                if aspect > 1.0 {
                    t
                } else {
                    t * aspect
                }
            }
        };
        Self {
            to_world,
            tan_x,
            tan_y: tan_x / aspect,
            near,
            far,
            fov_x: 2.0 * tan_x.atan().to_degrees(),
        }
    }

    /// The ray through normalised film position `(sx, sy) ∈ [0,1]²` (0,0 = top left).
    pub fn ray(&self, sx: f64, sy: f64) -> Ray {
        let d_cam = Vec3::new(
            -(2.0 * sx - 1.0) * self.tan_x,
            -(2.0 * sy - 1.0) * self.tan_y,
            1.0,
        );
        let inv_z = 1.0 / d_cam.length();
        let d = self.to_world.vector(d_cam).normalize();
        let o = self.to_world.point(Vec3::ZERO);
        // The near and far planes are planes (z = const), so distances scale with 1/cos.
        let near = self.near / inv_z;
        let far = self.far / inv_z;
        let mut ray = Ray::new(o + d * near, d);
        ray.t_max = far - near;
        ray
    }
}

//! Affine transforms (4×4 matrices with their inverses): Mitsuba's `translate`, `rotate`,
//! `scale`, `matrix` and `lookat`.

use super::Vec3;

/// An affine transform as a 4×4 matrix with its inverse.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Row-major matrix.
    pub m: [[f64; 4]; 4],
    /// Its inverse.
    pub inv: [[f64; 4]; 4],
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

const IDENTITY4: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

fn mat_mul(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut r = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            r[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

/// Inverse of a 4×4 matrix by Gauss–Jordan elimination with partial pivoting; `None` when
/// singular.
fn mat_inverse(m: &[[f64; 4]; 4]) -> Option<[[f64; 4]; 4]> {
    let mut a = *m;
    let mut inv = IDENTITY4;
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        let scale = a.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs()));
        if !(a[pivot][col].abs() > 1e-14 * scale) {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let p = a[col][col];
        for j in 0..4 {
            a[col][j] /= p;
            inv[col][j] /= p;
        }
        for i in 0..4 {
            if i != col {
                let f = a[i][col];
                for j in 0..4 {
                    a[i][j] -= f * a[col][j];
                    inv[i][j] -= f * inv[col][j];
                }
            }
        }
    }
    Some(inv)
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Self = Self {
        m: IDENTITY4,
        inv: IDENTITY4,
    };

    /// From a row-major matrix; `None` when it is singular.
    pub fn from_matrix(m: [[f64; 4]; 4]) -> Option<Self> {
        if !m.iter().flatten().all(|v| v.is_finite()) {
            return None;
        }
        Some(Self {
            m,
            inv: mat_inverse(&m)?,
        })
    }

    /// Translation by `t`.
    pub fn translate(t: Vec3) -> Self {
        let mut m = IDENTITY4;
        let mut inv = IDENTITY4;
        for i in 0..3 {
            m[i][3] = t[i];
            inv[i][3] = -t[i];
        }
        Self { m, inv }
    }

    /// Non-uniform scale; `None` if a factor is zero.
    pub fn scale(s: Vec3) -> Option<Self> {
        let mut m = IDENTITY4;
        for i in 0..3 {
            m[i][i] = s[i];
        }
        Self::from_matrix(m)
    }

    /// Rotation by `degrees` about `axis` (right-handed).
    ///
    /// As in Mitsuba 3, the axis is used as given (Rodrigues' formula is not normalised):
    /// an axis that is not of unit length also scales. Scenes written for Mitsuba render
    /// the same; give unit axes for a pure rotation.
    pub fn rotate(axis: Vec3, degrees: f64) -> Option<Self> {
        let a = axis;
        if a.length_squared() == 0.0 {
            return None;
        }
        let (s, c) = degrees.to_radians().sin_cos();
        let t = 1.0 - c;
        let m = [
            [
                t * a.x * a.x + c,
                t * a.x * a.y - s * a.z,
                t * a.x * a.z + s * a.y,
                0.0,
            ],
            [
                t * a.x * a.y + s * a.z,
                t * a.y * a.y + c,
                t * a.y * a.z - s * a.x,
                0.0,
            ],
            [
                t * a.x * a.z - s * a.y,
                t * a.y * a.z + s * a.x,
                t * a.z * a.z + c,
                0.0,
            ],
            [0.0, 0.0, 0.0, 1.0],
        ];
        Self::from_matrix(m)
    }

    /// Mitsuba's `lookat`: camera at `origin` looking at `target` (+z forward), `up`.
    pub fn look_at(origin: Vec3, target: Vec3, up: Vec3) -> Option<Self> {
        let dir = (target - origin).normalize();
        let left = up.normalize().cross(dir).normalize();
        if dir.length_squared() == 0.0 || left.length_squared() == 0.0 {
            return None;
        }
        let new_up = dir.cross(left);
        let m = [
            [left.x, new_up.x, dir.x, origin.x],
            [left.y, new_up.y, dir.y, origin.y],
            [left.z, new_up.z, dir.z, origin.z],
            [0.0, 0.0, 0.0, 1.0],
        ];
        Self::from_matrix(m)
    }

    /// `self ∘ other`: apply `other` first, then `self`.
    pub fn then_after(&self, other: &Self) -> Self {
        Self {
            m: mat_mul(&self.m, &other.m),
            inv: mat_mul(&other.inv, &self.inv),
        }
    }

    /// Transform a point.
    #[inline]
    pub fn point(&self, p: Vec3) -> Vec3 {
        let m = &self.m;
        let x = m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3];
        let y = m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3];
        let z = m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3];
        let w = m[3][0] * p.x + m[3][1] * p.y + m[3][2] * p.z + m[3][3];
        if w == 1.0 {
            Vec3::new(x, y, z)
        } else {
            Vec3::new(x, y, z) / w
        }
    }

    /// Transform a vector (no translation).
    #[inline]
    pub fn vector(&self, v: Vec3) -> Vec3 {
        let m = &self.m;
        Vec3::new(
            m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
        )
    }

    /// Transform a normal (inverse transpose), not normalised.
    #[inline]
    pub fn normal(&self, n: Vec3) -> Vec3 {
        let i = &self.inv;
        Vec3::new(
            i[0][0] * n.x + i[1][0] * n.y + i[2][0] * n.z,
            i[0][1] * n.x + i[1][1] * n.y + i[2][1] * n.z,
            i[0][2] * n.x + i[1][2] * n.y + i[2][2] * n.z,
        )
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Self {
        Self {
            m: self.inv,
            inv: self.m,
        }
    }

    /// True when the upper 3×3 has a negative determinant (flips handedness).
    pub fn flips_handedness(&self) -> bool {
        let m = &self.m;
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        det < 0.0
    }
}

//! Vectors, colours, frames and transforms (f64 throughout; the BVH alone works in f32).

use std::ops::{Add, AddAssign, Div, DivAssign, Index, Mul, MulAssign, Neg, Sub, SubAssign};

mod transform;

pub use transform::Transform;

macro_rules! triple {
    ($name:ident, $a:ident, $b:ident, $c:ident, $doc:literal) => {
        #[doc = $doc]
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct $name {
            #[allow(missing_docs)]
            pub $a: f64,
            #[allow(missing_docs)]
            pub $b: f64,
            #[allow(missing_docs)]
            pub $c: f64,
        }
        impl $name {
            /// From three components.
            #[inline]
            pub const fn new($a: f64, $b: f64, $c: f64) -> Self {
                Self { $a, $b, $c }
            }
            /// All components equal to `v`.
            #[inline]
            pub const fn splat(v: f64) -> Self {
                Self {
                    $a: v,
                    $b: v,
                    $c: v,
                }
            }
            /// All zero.
            pub const ZERO: Self = Self::splat(0.0);
            /// All one.
            pub const ONE: Self = Self::splat(1.0);
            /// Component-wise map.
            #[inline]
            pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
                Self::new(f(self.$a), f(self.$b), f(self.$c))
            }
            /// Component-wise combination.
            #[inline]
            pub fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
                Self::new(f(self.$a, o.$a), f(self.$b, o.$b), f(self.$c, o.$c))
            }
            /// Largest component.
            #[inline]
            pub fn max_component(self) -> f64 {
                self.$a.max(self.$b).max(self.$c)
            }
            /// Smallest component.
            #[inline]
            pub fn min_component(self) -> f64 {
                self.$a.min(self.$b).min(self.$c)
            }
            /// As an array.
            #[inline]
            pub fn to_array(self) -> [f64; 3] {
                [self.$a, self.$b, self.$c]
            }
            /// From an array.
            #[inline]
            pub fn from_array(a: [f64; 3]) -> Self {
                Self::new(a[0], a[1], a[2])
            }
            /// True when every component is finite.
            #[inline]
            pub fn is_finite(self) -> bool {
                self.$a.is_finite() && self.$b.is_finite() && self.$c.is_finite()
            }
        }
        impl Add for $name {
            type Output = Self;
            #[inline]
            fn add(self, o: Self) -> Self {
                Self::new(self.$a + o.$a, self.$b + o.$b, self.$c + o.$c)
            }
        }
        impl Sub for $name {
            type Output = Self;
            #[inline]
            fn sub(self, o: Self) -> Self {
                Self::new(self.$a - o.$a, self.$b - o.$b, self.$c - o.$c)
            }
        }
        impl Mul for $name {
            type Output = Self;
            #[inline]
            fn mul(self, o: Self) -> Self {
                Self::new(self.$a * o.$a, self.$b * o.$b, self.$c * o.$c)
            }
        }
        impl Div for $name {
            type Output = Self;
            #[inline]
            fn div(self, o: Self) -> Self {
                Self::new(self.$a / o.$a, self.$b / o.$b, self.$c / o.$c)
            }
        }
        impl Mul<f64> for $name {
            type Output = Self;
            #[inline]
            fn mul(self, s: f64) -> Self {
                Self::new(self.$a * s, self.$b * s, self.$c * s)
            }
        }
        impl Mul<$name> for f64 {
            type Output = $name;
            #[inline]
            fn mul(self, v: $name) -> $name {
                v * self
            }
        }
        impl Div<f64> for $name {
            type Output = Self;
            #[inline]
            fn div(self, s: f64) -> Self {
                self * (1.0 / s)
            }
        }
        impl Neg for $name {
            type Output = Self;
            #[inline]
            fn neg(self) -> Self {
                Self::new(-self.$a, -self.$b, -self.$c)
            }
        }
        impl AddAssign for $name {
            #[inline]
            fn add_assign(&mut self, o: Self) {
                *self = *self + o;
            }
        }
        impl SubAssign for $name {
            #[inline]
            fn sub_assign(&mut self, o: Self) {
                *self = *self - o;
            }
        }
        impl MulAssign for $name {
            #[inline]
            fn mul_assign(&mut self, o: Self) {
                *self = *self * o;
            }
        }
        impl MulAssign<f64> for $name {
            #[inline]
            fn mul_assign(&mut self, s: f64) {
                *self = *self * s;
            }
        }
        impl DivAssign<f64> for $name {
            #[inline]
            fn div_assign(&mut self, s: f64) {
                *self = *self / s;
            }
        }
        impl Index<usize> for $name {
            type Output = f64;
            #[inline]
            fn index(&self, i: usize) -> &f64 {
                match i {
                    0 => &self.$a,
                    1 => &self.$b,
                    _ => &self.$c,
                }
            }
        }
    };
}

triple!(Vec3, x, y, z, "A 3-D point, vector or normal.");
triple!(
    Color,
    r,
    g,
    b,
    "Linear RGB radiance, reflectance or throughput."
);

impl Vec3 {
    /// Dot product.
    #[inline]
    pub fn dot(self, o: Self) -> f64 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product.
    #[inline]
    pub fn cross(self, o: Self) -> Self {
        Self::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    /// Euclidean length.
    #[inline]
    pub fn length(self) -> f64 {
        self.dot(self).sqrt()
    }
    /// Squared length.
    #[inline]
    pub fn length_squared(self) -> f64 {
        self.dot(self)
    }
    /// Unit vector in the same direction (zero stays zero).
    #[inline]
    pub fn normalize(self) -> Self {
        let l = self.length();
        if l > 0.0 {
            self / l
        } else {
            self
        }
    }
}

impl Color {
    /// Luminance (Rec. 709 / sRGB primaries).
    #[inline]
    pub fn luminance(self) -> f64 {
        0.2126 * self.r + 0.7152 * self.g + 0.0722 * self.b
    }
    /// True when every channel is zero.
    #[inline]
    pub fn is_black(self) -> bool {
        self.r == 0.0 && self.g == 0.0 && self.b == 0.0
    }
}

/// A ray `o + t d`, `t ∈ (0, t_max)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Origin.
    pub o: Vec3,
    /// Direction (unit length unless stated otherwise).
    pub d: Vec3,
    /// Largest distance of interest.
    pub t_max: f64,
}

impl Ray {
    /// A ray from `o` along `d` to infinity.
    pub fn new(o: Vec3, d: Vec3) -> Self {
        Self {
            o,
            d,
            t_max: f64::INFINITY,
        }
    }
    /// The point at distance `t`.
    #[inline]
    pub fn at(&self, t: f64) -> Vec3 {
        self.o + self.d * t
    }
}

/// An orthonormal basis with `n` as its z axis (the local shading frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Tangent (x).
    pub s: Vec3,
    /// Bitangent (y).
    pub t: Vec3,
    /// Normal (z).
    pub n: Vec3,
}

impl Frame {
    /// A frame around unit normal `n` (Duff et al. 2017, branchless).
    pub fn from_normal(n: Vec3) -> Self {
        let sign = 1.0f64.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        Self {
            s: Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
            t: Vec3::new(b, sign + n.y * n.y * a, -n.y),
            n,
        }
    }
    /// A frame from normal `n` and a tangent hint `s` (Gram–Schmidt).
    pub fn from_normal_tangent(n: Vec3, s: Vec3) -> Self {
        let s = (s - n * n.dot(s)).normalize();
        if s.length_squared() < 0.5 {
            return Self::from_normal(n);
        }
        Self {
            s,
            t: n.cross(s),
            n,
        }
    }
    /// World → local.
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.s), v.dot(self.t), v.dot(self.n))
    }
    /// Local → world.
    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.s * v.x + self.t * v.y + self.n * v.z
    }
}

/// The error function (Numerical Recipes' Chebyshev fit of erfc, relative error < 1.2e-7).
pub fn erf(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87
                                        + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if x >= 0.0 {
        1.0 - r
    } else {
        r - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transform_inverse_roundtrip() {
        let t = Transform::translate(Vec3::new(1.0, 2.0, 3.0))
            .then_after(&Transform::rotate(Vec3::new(1.0, 1.0, 0.0), 33.0).unwrap())
            .then_after(&Transform::scale(Vec3::new(2.0, 0.5, 3.0)).unwrap());
        let p = Vec3::new(0.3, -0.7, 1.1);
        let q = t.inverse().point(t.point(p));
        assert!((q - p).length() < 1e-12);
        // Normals stay perpendicular to transformed tangents.
        let (tan, n) = (Vec3::new(1.0, 2.0, 0.0), Vec3::new(-2.0, 1.0, 0.5));
        assert!(tan.dot(Vec3::new(-2.0, 1.0, 0.0)).abs() < 1e-12);
        let n2 = Vec3::new(-2.0, 1.0, 0.0);
        assert!(t.vector(tan).dot(t.normal(n2)).abs() < 1e-12);
        let _ = n;
        assert!(Transform::from_matrix([[0.0; 4]; 4]).is_none());
    }

    #[test]
    fn frames_are_orthonormal() {
        for n in [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.6, 0.0, 0.8),
            Vec3::new(-0.48, 0.6, -0.64),
        ] {
            let f = Frame::from_normal(n);
            assert!((f.s.length() - 1.0).abs() < 1e-12 && (f.t.length() - 1.0).abs() < 1e-12);
            assert!(
                f.s.dot(f.t).abs() < 1e-12 && f.s.dot(n).abs() < 1e-12 && f.t.dot(n).abs() < 1e-12
            );
            let v = Vec3::new(0.1, 0.2, 0.3);
            assert!((f.to_world(f.to_local(v)) - v).length() < 1e-12);
        }
    }

    #[test]
    fn look_at_points_z_at_target() {
        let t = Transform::look_at(
            Vec3::new(0.0, 1.0, 5.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        )
        .unwrap();
        let d = t.vector(Vec3::new(0.0, 0.0, 1.0));
        assert!((d - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-12);
        assert!((t.point(Vec3::ZERO) - Vec3::new(0.0, 1.0, 5.0)).length() < 1e-12);
    }
}

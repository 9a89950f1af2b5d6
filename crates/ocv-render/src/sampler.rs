//! Random numbers as a pure function of `(seed, pixel, sample, dimension)`.
//!
//! Two samplers, as Mitsuba names them: `independent` (uniform, independent numbers) and
//! `stratified` (every dimension of a pixel's `sample_count` samples is stratified into
//! `sample_count` strata, visited in a per-pixel, per-dimension random permutation, with a
//! random jitter inside the stratum, or at its centre with `jitter` false). Mitsuba 3's
//! `stratified` puts a 2D draw on a jittered √n × √n grid instead; see `docs/benchmarks.md`
//! for what that changes and why it is not done yet. Neither sampler depends on thread
//! scheduling, so an image is bit-identical for any thread count, and estimators compared
//! with the same seed see the same numbers (common random numbers).

use crate::scene::props::Props;
use crate::scene::xml::Node;
use crate::scene::{SceneError, SceneResult};

/// Which sampler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SamplerKind {
    /// Independent uniform numbers.
    Independent,
    /// Per-dimension stratified, permuted, jittered.
    Stratified,
}

/// Sampler settings (`<sampler>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SamplerSpec {
    /// Which sampler.
    pub kind: SamplerKind,
    /// Samples per pixel.
    pub sample_count: u32,
    /// Seed.
    pub seed: u64,
    /// Stratified: jitter inside each stratum (false: stratum centres, as Mitsuba's
    /// `jitter`).
    pub jitter: bool,
}

/// The random stream of one pixel sample.
#[derive(Debug, Clone)]
pub struct PixelSampler {
    kind: SamplerKind,
    jitter: bool,
    pixel: u64,
    key: u64,
    sample: u32,
    count: u32,
    dim: u32,
}

#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[inline]
fn to_unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Kensler's permutation of `i` in `0..n` keyed by `key` (bijective for any `n`).
fn permute(mut i: u32, n: u32, key: u32) -> u32 {
    if n <= 1 {
        return 0;
    }
    let mut w = n - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= key;
        i = i.wrapping_mul(0xe170_893d);
        i ^= key >> 16;
        i ^= (i & w) >> 4;
        i ^= key >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= key >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | key >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < n {
            break;
        }
    }
    (i.wrapping_add(key)) % n
}

impl PixelSampler {
    /// The stream of sample `sample` (of `spec.sample_count`) of pixel `pixel`, with a
    /// `stream` index to separate independent uses (e.g. several passes).
    pub fn new(spec: &SamplerSpec, pixel: u64, sample: u32, stream: u64) -> Self {
        let key =
            mix(spec.seed
                ^ mix(pixel.wrapping_add(mix(stream.wrapping_add(0x5851_f42d_4c95_7f2d)))));
        Self {
            kind: spec.kind,
            jitter: spec.jitter,
            pixel,
            key,
            sample,
            count: spec.sample_count.max(1),
            dim: 0,
        }
    }

    /// The pixel this stream belongs to (`y · width + x`): integrators that keep state per
    /// pixel (the pooled estimators of `dms`) index it with this.
    pub fn pixel(&self) -> u64 {
        self.pixel
    }

    /// The next number in `[0, 1)`.
    #[inline]
    pub fn next_1d(&mut self) -> f64 {
        let d = self.dim;
        self.dim += 1;
        let dim_key = mix(self.key ^ u64::from(d).wrapping_mul(0x9e37_79b9_7f4a_7c15));
        match self.kind {
            SamplerKind::Independent => to_unit(mix(dim_key ^ u64::from(self.sample))),
            SamplerKind::Stratified => {
                let stratum = permute(self.sample, self.count, dim_key as u32);
                let jitter = if self.jitter {
                    to_unit(mix(dim_key ^ (u64::from(self.sample) << 32 | 0xffff)))
                } else {
                    0.5
                };
                ((f64::from(stratum) + jitter) / f64::from(self.count)).min(1.0 - f64::EPSILON)
            }
        }
    }

    /// The next two numbers (each stratified on its own with the stratified sampler).
    #[inline]
    pub fn next_2d(&mut self) -> [f64; 2] {
        [self.next_1d(), self.next_1d()]
    }
}

impl SamplerSpec {
    /// `independent` or `stratified`: `sample_count` (4), `seed` (0), stratified's `jitter`
    /// (true).
    pub fn from_node(n: &Node) -> SceneResult<Self> {
        let t = n.required("type")?;
        let kind = match t.value.as_str() {
            "independent" => SamplerKind::Independent,
            "stratified" => SamplerKind::Stratified,
            other => {
                return Err(
                    SceneError::at(&t.loc, format!("unknown sampler type \"{other}\""))
                        .hint("supported sampler types: independent, stratified"),
                )
            }
        };
        let mut p = Props::new(n)?;
        let sample_count = p.int("sample_count", 4, 1, 1 << 24)? as u32;
        let seed = p.int("seed", 0, 0, i64::MAX)? as u64;
        let jitter = if kind == SamplerKind::Stratified {
            p.bool("jitter", true)?
        } else {
            true
        };
        p.finish()?;
        Ok(Self {
            kind,
            sample_count,
            seed,
            jitter,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pearson's statistic of `bins` against `expected` counts in every bin.
    fn chi_square(bins: &[u32], expected: f64) -> f64 {
        bins.iter()
            .map(|&b| (f64::from(b) - expected).powi(2) / expected)
            .sum()
    }

    #[test]
    fn permutation_is_bijective() {
        for n in [1u32, 2, 3, 7, 16, 100] {
            for key in [0u32, 1, 0xdead_beef] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let p = permute(i, n, key) as usize;
                    assert!(!seen[p]);
                    seen[p] = true;
                }
            }
        }
    }

    #[test]
    fn stratified_covers_every_stratum_and_is_deterministic() {
        let spec = SamplerSpec {
            kind: SamplerKind::Stratified,
            sample_count: 16,
            seed: 3,
            jitter: true,
        };
        for dim in 0..4 {
            let mut strata = vec![0; 16];
            for s in 0..16 {
                let mut p = PixelSampler::new(&spec, 77, s, 0);
                let mut v = 0.0;
                for _ in 0..=dim {
                    v = p.next_1d();
                }
                assert!((0.0..1.0).contains(&v));
                strata[(v * 16.0) as usize] += 1;
                let mut q = PixelSampler::new(&spec, 77, s, 0);
                let mut w = 0.0;
                for _ in 0..=dim {
                    w = q.next_1d();
                }
                assert_eq!(v.to_bits(), w.to_bits());
            }
            assert!(strata.iter().all(|c| *c == 1), "{strata:?}");
        }
    }

    #[test]
    fn stratified_2d_stratifies_each_number() {
        // Each number of a 2D draw is stratified on its own.
        let spec = SamplerSpec {
            kind: SamplerKind::Stratified,
            sample_count: 8,
            seed: 5,
            jitter: true,
        };
        let (mut xs, mut ys) = (vec![0; 8], vec![0; 8]);
        for s in 0..8 {
            let v = PixelSampler::new(&spec, 12, s, 0).next_2d();
            xs[(v[0] * 8.0) as usize] += 1;
            ys[(v[1] * 8.0) as usize] += 1;
        }
        assert!(xs.iter().chain(&ys).all(|c| *c == 1), "{xs:?} {ys:?}");
    }

    #[test]
    fn stratified_2d_is_uniform_over_pixels() {
        // Over many pixels (independent permutations and jitters), a 2D draw is uniform:
        // chi-square over a 10 × 10 histogram (99 degrees of freedom; 148.2 is the 0.999
        // quantile).
        let spec = SamplerSpec {
            kind: SamplerKind::Stratified,
            sample_count: 16,
            seed: 9,
            jitter: true,
        };
        let mut bins = [0u32; 100];
        for px in 0..1250u64 {
            for s in 0..16 {
                let mut p = PixelSampler::new(&spec, px, s, 0);
                p.next_1d();
                let v = p.next_2d();
                bins[(v[1] * 10.0) as usize * 10 + (v[0] * 10.0) as usize] += 1;
            }
        }
        let chi2 = chi_square(&bins, 200.0);
        assert!(chi2 < 148.2, "{chi2}");
    }

    #[test]
    fn stratified_without_jitter_gives_cell_centres() {
        let spec = SamplerSpec {
            kind: SamplerKind::Stratified,
            sample_count: 4,
            seed: 1,
            jitter: false,
        };
        let mut seen = Vec::new();
        for s in 0..4 {
            let mut p = PixelSampler::new(&spec, 3, s, 0);
            seen.push(p.next_1d());
            seen.extend(p.next_2d());
        }
        assert!(
            seen.iter()
                .all(|a| [0.125, 0.375, 0.625, 0.875].contains(a)),
            "{seen:?}"
        );
    }

    #[test]
    fn independent_is_uniform() {
        let spec = SamplerSpec {
            kind: SamplerKind::Independent,
            sample_count: 4,
            seed: 0,
            jitter: true,
        };
        let mut bins = [0u32; 10];
        for px in 0..2000u64 {
            let mut p = PixelSampler::new(&spec, px, 1, 0);
            for _ in 0..5 {
                bins[(p.next_1d() * 10.0) as usize] += 1;
            }
        }
        // Chi-square with 9 degrees of freedom; 27.9 is the 0.999 quantile.
        let chi2 = chi_square(&bins, 1000.0);
        assert!(chi2 < 27.9, "{chi2} {bins:?}");
    }
}

//! Random numbers as a pure function of `(seed, pixel, sample, dimension)`.
//!
//! Two samplers, as Mitsuba names them: `independent` (uniform, independent numbers) and
//! `stratified`. With `stratified`, a 1D draw of a pixel's `sample_count` = n samples is
//! stratified into n strata, visited in a per-pixel, per-draw random permutation, with a
//! random jitter inside the stratum (or at its centre with `jitter` false). A 2D draw
//! (film position, light and BSDF directions) of n ≥ 2 samples is *multi-jittered* (Chiu,
//! Shirley and Wang 1994, built as Kensler 2013's correlated multi-jittered sampling, for
//! any n): one sample in each of n strata along the grid's rows, none two in one stratum
//! across them, and one in each cell of an m × k grid (m = ⌊√n⌋, k = ⌈n/m⌉, filled row by
//! row; a square count gives Mitsuba 3's √n × √n grid with n strata on either axis). The
//! first number always has the n strata, so a choice made from it (the emitter, from
//! `u[0]`, which is then rescaled) is stratified as a 1D number's. Mitsuba's grid alone has
//! only √n strata per axis, which is worse where the integrand varies along one axis (an
//! axis-aligned light's edge in a pixel: the image mean of a 24 × 24 Cornell box at 4 spp
//! varied 1.7× as much across seeds); two separately stratified numbers leave the 2D cells
//! unstratified (1.8–2× Mitsuba's relMSE on glossy and textured scenes). Neither sampler
//! depends on thread scheduling, so an image is bit-identical for any thread count, and
//! estimators compared with the same seed see the same numbers
//! (common random numbers).

use crate::scene::props::Props;
use crate::scene::xml::Node;
use crate::scene::{SceneError, SceneResult};

/// Which sampler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SamplerKind {
    /// Independent uniform numbers.
    Independent,
    /// Stratified per draw (1D strata, 2D multi-jittered), permuted, jittered.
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
    /// Stratified: jitter inside each stratum (false: stratum centres, Mitsuba's `jitter`;
    /// a multi-jittered 2D draw then sits at the centres of its strata of x and y, where
    /// Mitsuba's grid puts it at the centre of its cell).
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
    /// The grid of the multi-jittered 2D draws, and the sample count `n` (`grid.n.d`: the
    /// set's points, the pixel's samples or a group's).
    grid: MjGrid,
    dim: u32,
}

/// The pixel streams of one sampler spec ([`PixelSampler::new`]'s), with what they share
/// computed once: the multi-jittered grid of the sample count and its divisions.
#[derive(Debug, Clone)]
pub struct SampleStreams {
    spec: SamplerSpec,
    grid: MjGrid,
}

impl SampleStreams {
    /// The streams of `spec`.
    pub fn new(spec: &SamplerSpec) -> Self {
        Self {
            spec: *spec,
            grid: MjGrid::new(spec.sample_count.max(1)),
        }
    }

    /// [`PixelSampler::new`]`(spec, pixel, sample, stream)`.
    #[inline]
    pub fn stream(&self, pixel: u64, sample: u32, stream: u64) -> PixelSampler {
        let spec = &self.spec;
        let key =
            mix(spec.seed
                ^ mix(pixel.wrapping_add(mix(stream.wrapping_add(0x5851_f42d_4c95_7f2d)))));
        PixelSampler {
            kind: spec.kind,
            jitter: spec.jitter,
            pixel,
            key,
            sample,
            grid: self.grid,
            dim: 0,
        }
    }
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

/// Division of 32-bit numbers by a fixed `d ≥ 1` as multiplications (Lemire, Kaser and
/// Kurz 2019, "Faster remainder by direct computation"): with `c = ⌈2⁶⁴ / d⌉`, `x / d` is
/// the high half of `c·x` and `x mod d` that of `(c·x mod 2⁶⁴)·d`, exact for every 32-bit
/// `x`. The sampler divides by a pixel's sample count and its grid's sides in every 2D
/// draw, where a `div` instruction's latency was a fifth of the draw's time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Divisor {
    d: u32,
    /// `⌈2⁶⁴ / d⌉` mod 2⁶⁴ (0 for `d = 1`).
    c: u64,
}

impl Divisor {
    /// Division by `d` (`max(d, 1)`).
    fn new(d: u32) -> Self {
        let d = d.max(1);
        Self {
            d,
            c: (u64::MAX / u64::from(d)).wrapping_add(1),
        }
    }

    /// `x / d`.
    #[inline(always)]
    fn div(self, x: u32) -> u32 {
        if self.d == 1 {
            return x;
        }
        ((u128::from(self.c) * u128::from(x)) >> 64) as u32
    }

    /// `x mod d`.
    #[inline(always)]
    fn rem(self, x: u32) -> u32 {
        let low = self.c.wrapping_mul(u64::from(x));
        ((u128::from(low) * u128::from(self.d)) >> 64) as u32
    }
}

/// Kensler's permutation of `i` in `0..n` keyed by `key` (bijective for any `n`).
#[inline(always)]
fn permute(mut i: u32, by: Divisor, key: u32) -> u32 {
    let n = by.d;
    if n <= 1 {
        return 0;
    }
    // The smallest all-ones mask covering n − 1.
    let w = u32::MAX >> (n - 1).leading_zeros();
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
    by.rem(i.wrapping_add(key))
}

impl PixelSampler {
    /// The stream of sample `sample` (of `spec.sample_count`) of pixel `pixel`, with a
    /// `stream` index to separate independent uses (e.g. several passes). A renderer
    /// making many streams of one spec makes them with [`SampleStreams`] (the spec's
    /// grid and divisions computed once).
    pub fn new(spec: &SamplerSpec, pixel: u64, sample: u32, stream: u64) -> Self {
        SampleStreams::new(spec).stream(pixel, sample, stream)
    }

    /// The number of points of the set this stream's draws belong to (the pixel's samples,
    /// or a draw group's).
    #[inline(always)]
    fn count(&self) -> u32 {
        self.grid.n.d
    }

    /// The pixel this stream belongs to (`y · width + x`): integrators that keep state per
    /// pixel (the pooled estimators of `dms`) index it with this.
    pub fn pixel(&self) -> u64 {
        self.pixel
    }

    /// Strata per number across the pixel's samples: the sample count with the
    /// stratified sampler, 1 with the independent one.
    pub fn strata(&self) -> u32 {
        match self.kind {
            SamplerKind::Stratified => self.count(),
            SamplerKind::Independent => 1,
        }
    }

    /// A group of `members` draws that every sample of the pixel makes at the same step
    /// (the shading samples of one technique in an estimate), read from `shared_dim`
    /// dimensions on: see [`group_member`](Self::group_member). `None` when the set would
    /// be too large for the sampler's index (over 2³⁰ points): each member then reads its
    /// own dimensions.
    pub fn draw_group(&self, members: u32, shared_dim: u32) -> Option<DrawGroup> {
        let count = self
            .count()
            .checked_mul(members)
            .filter(|n| *n <= 1 << 30)?;
        Some(DrawGroup {
            members,
            // One member: the pixel's own set (its grid already made).
            grid: if members == 1 {
                self.grid
            } else {
                MjGrid::new(count)
            },
            shared_dim,
        })
    }

    /// The stream of member `member` of `group`. With the stratified sampler the group's
    /// draws of all the pixel's samples form **one** stratified set of `count × members`
    /// points (every member reads the same dimensions), where separate dimensions per
    /// member would stratify each member only across the pixel's `count` samples. With
    /// the independent sampler, independent numbers either way. Without a group (or for
    /// a member past its count) the stream reads dimensions `own_dim` on. The caller then
    /// [`skip`](Self::skip)s the dimensions the group spans, so later draws keep their
    /// dimensions.
    #[inline]
    pub fn group_member(&self, group: Option<&DrawGroup>, member: u32, own_dim: u32) -> Self {
        let mut s = self.clone();
        match group {
            Some(g) if member < g.members => {
                s.sample = self.sample * g.members + member;
                s.grid = g.grid;
                s.dim += g.shared_dim;
            }
            _ => s.dim += own_dim,
        }
        s
    }

    /// Skips `dims` dimensions (those a group of [`group_member`](Self::group_member)
    /// streams spanned).
    pub fn skip(&mut self, dims: u32) {
        self.dim += dims;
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
                let stratum = permute(self.sample, self.grid.n, dim_key as u32);
                let jitter = if self.jitter {
                    to_unit(mix(dim_key ^ (u64::from(self.sample) << 32 | 0xffff)))
                } else {
                    0.5
                };
                ((f64::from(stratum) + jitter) / f64::from(self.count())).min(1.0 - f64::EPSILON)
            }
        }
    }

    /// The next two numbers. With the stratified sampler, a point of the pixel's
    /// multi-jittered pattern for this draw (see `MjGrid`): the pixel's n samples are
    /// assigned to the pattern's points in a random permutation; the pattern has one point
    /// in each of the n strata along its rows, one in each cell of its m × k grid and no
    /// two in one of the m·k strata across the rows. The rows run along y when the grid is
    /// full (then both axes have n strata) and along x otherwise, so the first number
    /// always has n strata. With the independent sampler (or one sample), two
    /// independent numbers. A 2D draw uses two dimensions either way.
    #[inline]
    pub fn next_2d(&mut self) -> [f64; 2] {
        if self.kind != SamplerKind::Stratified || self.grid.m == 0 {
            return [self.next_1d(), self.next_1d()];
        }
        self.multi_jittered()
    }

    /// The multi-jittered 2D draw of [`next_2d`](Self::next_2d) (stratified sampler).
    fn multi_jittered(&mut self) -> [f64; 2] {
        let d = self.dim;
        self.dim += 2;
        let dim_key = mix(self.key ^ u64::from(d).wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let MjGrid {
            m,
            k,
            n: by_n,
            by_m,
            by_k,
            by_r,
        } = self.grid;
        let n = self.count();
        let point = permute(self.sample, by_n, dim_key as u32);
        let (i, j) = (by_m.rem(point), by_m.div(point));
        let shuffles = mix(dim_key ^ 0x2545_f491_4f6c_dd1d);
        let sy = permute(j, by_k, (shuffles >> 32) as u32);
        let (jx, jy) = if self.jitter {
            let s = u64::from(self.sample) << 32;
            (
                to_unit(mix(dim_key ^ (s | 0xffff))),
                to_unit(mix(dim_key ^ (s | 0xfffe))),
            )
        } else {
            (0.5, 0.5)
        };
        let cells = m * k;
        let (column, sub_y) = if cells == n {
            // A full grid: every column holds k points and every row m.
            (i, permute(i, by_m, shuffles as u32))
        } else {
            // The last row holds only r = n − (k − 1)·m points: the columns are shuffled so
            // that each point's x is uniform (they hold k or k − 1 points), and the last
            // row's points take the r strata of y left to it.
            let column = permute(i, by_m, (shuffles >> 16) as u32);
            if j + 1 < k {
                (column, permute(i, by_m, shuffles as u32))
            } else {
                // The last row's r = n − (k − 1)·m points.
                (column, permute(i, by_r, (shuffles >> 8) as u32))
            }
        };
        let across = ((f64::from(column * k + sy) + jx) / f64::from(cells)).min(1.0 - f64::EPSILON);
        let along = ((f64::from(j * m + sub_y) + jy) / f64::from(n)).min(1.0 - f64::EPSILON);
        if cells == n {
            [across, along]
        } else {
            // The first number is the one with exactly n strata: a choice made from it (an
            // emitter from L, `u[0] · L`) then gives each choice ⌊n/L⌋ or ⌈n/L⌉ samples,
            // exactly n/L when L divides n, as a 1D stratified number would; with the m·k
            // strata some empty, 5 lamps at 40 spp got 8 ± 1 each (relMSE 3.4x).
            [along, across]
        }
    }
}

/// A group of draws sharing dimensions ([`PixelSampler::draw_group`]): its members per
/// pixel sample and the stratified set they make.
#[derive(Debug, Clone, Copy)]
pub struct DrawGroup {
    /// Members per pixel sample.
    members: u32,
    /// The set's grid; its count (`grid.n.d`) is its points, the pixel's samples ×
    /// `members`.
    grid: MjGrid,
    shared_dim: u32,
}

/// The grid of a pixel's multi-jittered 2D pattern of n samples: m = ⌊√n⌋ columns and
/// k = ⌈n / m⌉ rows, filled row by row, so every row but perhaps the last is full. Point
/// `(i, j)` (column i, row j) has x in column i at sub-stratum `sy(j)` of the column's k,
/// and y in row j (of height m/n) at sub-stratum `sx(i)` of the row's m, for random
/// permutations `sx`, `sy` (Kensler 2013's correlated multi-jittered sampling); a square
/// count is both Mitsuba's √n × √n grid and n strata on either axis. When the last row is
/// not full, the columns are shuffled (so each point's x stays uniform), x has m·k > n
/// strata, some empty, and y exactly n; the draw then returns (y, x), so that its first
/// number has the n strata.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct MjGrid {
    /// Columns; 0 when there is no 2D pattern (one sample).
    m: u32,
    /// Rows.
    k: u32,
    /// Division by the count n (also without a pattern: the 1D draws' permutation).
    n: Divisor,
    /// By `m`, by `k`, and by the last row's count `r = n − (k − 1)·m`.
    by_m: Divisor,
    by_k: Divisor,
    by_r: Divisor,
}

impl MjGrid {
    fn new(n: u32) -> Self {
        if n < 2 {
            let one = Divisor::new(1);
            return Self {
                m: 0,
                k: 0,
                n: Divisor::new(n),
                by_m: one,
                by_k: one,
                by_r: one,
            };
        }
        let mut m = f64::from(n).sqrt() as u32;
        // Guard the float square root at the edges of exact squares.
        while m * m > n {
            m -= 1;
        }
        while (m + 1) * (m + 1) <= n {
            m += 1;
        }
        let k = n.div_ceil(m);
        Self {
            m,
            k,
            n: Divisor::new(n),
            by_m: Divisor::new(m),
            by_k: Divisor::new(k),
            by_r: Divisor::new(n - (k - 1) * m),
        }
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

    /// Division and remainder by multiplication equal `/` and `%` for divisors and
    /// numbers at the edges (1, powers of two and their neighbours, the largest) and for
    /// random ones.
    #[test]
    fn divisions_by_multiplication_are_exact() {
        let mut z = 0x1234_5678_9abc_def0u64;
        let mut random = || {
            z = mix(z.wrapping_add(0x9e37_79b9_7f4a_7c15));
            z as u32
        };
        let mut edges = vec![0u32, 1, 2, 3, 5, 7, 1000, u32::MAX - 1, u32::MAX];
        for b in [4, 8, 15, 16, 24, 31] {
            edges.extend([(1u32 << b) - 1, 1 << b, (1 << b) + 1]);
        }
        let divisors: Vec<u32> = edges
            .iter()
            .copied()
            .filter(|d| *d > 0)
            .chain((0..200).map(|_| random() >> (random() % 32)))
            .map(|d| d.max(1))
            .collect();
        for &d in &divisors {
            let by = Divisor::new(d);
            let xs: Vec<u32> = edges
                .iter()
                .copied()
                .chain([d - 1, d, d.wrapping_add(1), d.wrapping_mul(3)])
                .chain((0..500).map(|_| random()))
                .collect();
            for x in xs {
                assert_eq!(by.div(x), x / d, "{x} / {d}");
                assert_eq!(by.rem(x), x % d, "{x} % {d}");
            }
        }
        assert_eq!(Divisor::new(0), Divisor::new(1));
    }

    #[test]
    fn permutation_is_bijective() {
        for n in [1u32, 2, 3, 7, 16, 100] {
            for key in [0u32, 1, 0xdead_beef] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let p = permute(i, Divisor::new(n), key) as usize;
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
    fn stratified_2d_is_multi_jittered_for_any_count() {
        // Every draw puts one of the pixel's n samples in each of the n strata along the
        // grid's rows, no two in one of the m·k strata across them (all of them when the
        // grid is full), and one in each cell of the m × k grid's full rows and at most one
        // in a cell of the last; a square count has n strata on either axis and fills
        // Mitsuba's √n × √n grid. The first number always has the n strata (the rows run
        // along it when the last row is not full), so a choice made from it is stratified
        // as a 1D number's. The same numbers again for the same (pixel, sample, draw).
        for n in [2u32, 3, 4, 5, 7, 8, 12, 16, 63, 64, 128, 256, 380] {
            let MjGrid { m, k, .. } = MjGrid::new(n);
            assert!(m * m <= n && (m + 1) * (m + 1) > n && m * k >= n && m * (k - 1) < n);
            let (m, k) = (m as usize, k as usize);
            let full = m * k == n as usize;
            let spec = SamplerSpec {
                kind: SamplerKind::Stratified,
                sample_count: n,
                seed: 5,
                jitter: true,
            };
            for draw in 0..4 {
                let (mut cells, mut xs, mut ys, mut firsts) = (
                    vec![0; m * k],
                    vec![0; m * k],
                    vec![0; n as usize],
                    vec![0; n as usize],
                );
                for s in 0..n {
                    let at = |s| {
                        let mut p = PixelSampler::new(&spec, 12, s, 3);
                        p.next_1d();
                        let mut v = [0.0; 2];
                        for _ in 0..=draw {
                            v = p.next_2d();
                        }
                        v
                    };
                    let v = at(s);
                    assert_eq!(v.map(f64::to_bits), at(s).map(f64::to_bits));
                    assert!(v.iter().all(|c| (0.0..1.0).contains(c)), "{v:?}");
                    firsts[(v[0] * f64::from(n)) as usize] += 1;
                    // (across, along) the rows.
                    let (x, y) = if full { (v[0], v[1]) } else { (v[1], v[0]) };
                    let y_stratum = (y * f64::from(n)) as usize;
                    let (column, row) = ((x * m as f64) as usize, y_stratum / m);
                    cells[row * m + column] += 1;
                    xs[(x * (m * k) as f64) as usize] += 1;
                    ys[y_stratum] += 1;
                }
                let what = format!("n {n} ({m} x {k}) draw {draw}");
                assert!(firsts.iter().all(|c| *c == 1), "{what}: u[0] {firsts:?}");
                assert!(ys.iter().all(|c| *c == 1), "{what}: y strata {ys:?}");
                assert!(xs.iter().all(|c| *c <= 1), "{what}: x strata {xs:?}");
                assert!(!full || xs.iter().all(|c| *c == 1), "{what}: x {xs:?}");
                assert!(cells.iter().all(|c| *c <= 1), "{what}: cells {cells:?}");
                assert!(
                    cells[..m * (k - 1)].iter().all(|c| *c == 1),
                    "{what}: cells {cells:?}"
                );
            }
        }
    }

    #[test]
    fn a_group_of_draws_is_one_stratified_set_over_the_pixel() {
        // 5 camera samples, each with 3 members of a group (an estimate's samples of one
        // technique): their 2D draws are one multi-jittered set of 15, their 1D draws one
        // stratified set of 15; the draws after the group are the pixel's own again.
        let spec = SamplerSpec {
            kind: SamplerKind::Stratified,
            sample_count: 5,
            seed: 2,
            jitter: true,
        };
        let (n, members) = (15usize, 3u32);
        let (mut ys, mut ones, mut after) = (vec![0; n], vec![0; n], vec![0; 5]);
        for s in 0..5 {
            let mut p = PixelSampler::new(&spec, 41, s, 1);
            p.next_2d();
            let group = p.draw_group(members, 0);
            assert!(group.is_some());
            for j in 0..members {
                let mut m = p.group_member(group.as_ref(), j, 3 * j);
                let u = m.next_1d();
                let v = m.next_2d();
                ones[(u * n as f64) as usize] += 1;
                ys[(v[1] * n as f64) as usize] += 1;
            }
            p.skip(3 * members);
            after[(p.next_1d() * 5.0) as usize] += 1;
        }
        assert!(ones.iter().all(|c| *c == 1), "1D {ones:?}");
        assert!(ys.iter().all(|c| *c == 1), "2D y strata {ys:?}");
        assert!(after.iter().all(|c| *c == 1), "after the group {after:?}");
        // Too large a set for the index: each member on its own dimensions.
        let p = PixelSampler::new(&spec, 41, 0, 1);
        let group = p.draw_group(1 << 29, 0);
        assert!(group.is_none());
        let mut a = p.group_member(group.as_ref(), 1, 3);
        let mut b = p.clone();
        b.skip(3);
        assert_eq!(a.next_1d().to_bits(), b.next_1d().to_bits());
    }

    #[test]
    fn stratified_2d_is_uniform_over_pixels() {
        // Over many pixels (independent permutations and jitters), a 2D draw is uniform,
        // also when the grid's last row is not full (5, 7, 128): chi-square over a 10 × 10
        // histogram (99 degrees of freedom; 148.2 is the 0.999 quantile).
        for n in [16u32, 5, 7, 128] {
            let spec = SamplerSpec {
                kind: SamplerKind::Stratified,
                sample_count: n,
                seed: 9,
                jitter: true,
            };
            let mut bins = [0u32; 100];
            // Independent draws: the two numbers of a pixel's draw and its jitter are not
            // tied to one another (their correlation over all points is near 0).
            let (mut sxy, mut sx, mut sy, mut count) = (0.0, 0.0, 0.0, 0.0);
            for px in 0..u64::from(20_000 / n) {
                for s in 0..n {
                    let mut p = PixelSampler::new(&spec, px, s, 0);
                    p.next_1d();
                    let v = p.next_2d();
                    bins[(v[1] * 10.0) as usize * 10 + (v[0] * 10.0) as usize] += 1;
                    sxy += v[0] * v[1];
                    sx += v[0];
                    sy += v[1];
                    count += 1.0;
                }
            }
            let chi2 = chi_square(&bins, count / 100.0);
            assert!(chi2 < 148.2, "n {n}: {chi2}");
            // Correlation of x and y: its standard error is 1/√20000 = 0.007.
            let cov = sxy / count - (sx / count) * (sy / count);
            assert!(
                (cov * 12.0).abs() < 0.03,
                "n {n}: correlation {}",
                cov * 12.0
            );
        }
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

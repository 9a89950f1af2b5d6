//! Progressive rendering: independent passes (one random stream each) added into one
//! film, with the per-pass pixel luminances kept for an unbiased between-pass variance,
//! the render time, and a checkpoint file so an interrupted run resumes where it stopped.

use std::io::Read;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use ocv_render::film::Block;
use ocv_render::image::Image;
use ocv_render::integrator::Integrator;
use ocv_render::render::Pass;
use ocv_render::scene::Scene;

use crate::bias::{region_means, Bias, RegionSums};
use crate::exec::{render_local, PassOutput};
use crate::metrics::{luminance, Reference};

/// Version 2 added the checksum, version 3 the per-pass RGB sums (older files are refused
/// as "not an ocv checkpoint" and rendered again).
const MAGIC: &[u8; 8] = b"OCVACC03";
/// The header: magic, key, width, height, passes, spp, seconds.
const HEADER: usize = 56;
/// Checkpoints larger than this many pixels are refused before anything is allocated.
const MAX_PIXELS: u64 = 1 << 28;

/// The sum of a number of render passes of one scene.
#[derive(Debug, Clone)]
pub struct Accum {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// Filter-weighted sums of every sample of every pass.
    pub film: Block,
    /// Passes added.
    pub passes: u32,
    /// Samples per pixel, all passes together.
    pub spp: u64,
    /// Render seconds, all passes together (loading excluded).
    pub seconds: f64,
    /// Camera samples of the passes rendered in this process, and those of them whose
    /// radiance was NaN or infinite (dropped by the renderer); not kept in checkpoints.
    pub samples_taken: u64,
    /// See `samples_taken`.
    pub dropped: u64,
    /// Per pixel, the sum over passes of the pass image's R, G, B and luminance.
    pass_sum: Vec<[f64; 4]>,
    /// Per pixel, the sums over passes of their squares.
    pass_sq: Vec<[f64; 4]>,
    /// Per region (image, 4×4 cells), the passes' mean luminances, for the measured bias
    /// ([`crate::bias`]); not kept in checkpoints (a loaded accumulation starts them
    /// empty).
    pub regions: RegionSums,
}

impl Accum {
    /// Nothing rendered yet.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            film: Block::new(0, 0, width, height),
            passes: 0,
            spp: 0,
            seconds: 0.0,
            samples_taken: 0,
            dropped: 0,
            pass_sum: vec![[0.0; 4]; width * height],
            pass_sq: vec![[0.0; 4]; width * height],
            regions: RegionSums::default(),
        }
    }

    /// Renders one pass and adds it. Returns false (adding nothing) when `cancel` stopped
    /// it before it finished.
    pub fn render_pass(
        &mut self,
        scene: &Scene,
        integrator: &Integrator,
        pass: &Pass,
        threads: usize,
        progress: &(dyn Fn(usize, usize) + Sync),
        cancel: &AtomicBool,
    ) -> Result<bool, String> {
        let (w, h) = (scene.film.width as usize, scene.film.height as usize);
        if (w, h) != (self.width, self.height) {
            return Err(format!(
                "a {w}×{h} pass cannot be added to a {}×{} image",
                self.width, self.height
            ));
        }
        match render_local(scene, integrator, pass, threads, progress, cancel)? {
            Some(out) => {
                self.add_output(&out, pass.spp)?;
                Ok(true)
            }
            None => Ok(false),
        }
    }

    /// Adds a rendered pass of `spp` camera samples per pixel (from [`render_local`] here
    /// or from a worker elsewhere: the same output gives the same sums).
    pub fn add_output(&mut self, out: &PassOutput, spp: u32) -> Result<(), String> {
        let f = &out.film;
        if (f.x0, f.y0, f.w, f.h) != (0, 0, self.width, self.height) {
            return Err(format!(
                "a {}×{} pass cannot be added to a {}×{} image",
                f.w, f.h, self.width, self.height
            ));
        }
        self.film.add(f);
        self.samples_taken += out.samples;
        self.dropped += out.invalid;
        self.add_pass_image(&Image {
            width: self.width,
            height: self.height,
            data: f.resolve(),
        });
        self.spp += u64::from(spp);
        self.seconds += out.seconds;
        Ok(())
    }

    /// Adds an image made elsewhere as one pass of one sample per pixel (`spp` is what the
    /// image's renderer took, for the tables; no render time): the mean of the images so
    /// added is the accumulation's image, their spread its variance and its measured bias.
    pub fn add_image(&mut self, img: &Image, spp: u64) -> Result<(), String> {
        if (img.width, img.height) != (self.width, self.height)
            || img.data.len() != self.width * self.height
        {
            return Err(format!(
                "the image is {}×{} but the comparison's are {}×{}",
                img.width, img.height, self.width, self.height
            ));
        }
        if img.data.iter().any(|p| p.iter().any(|v| !v.is_finite())) {
            return Err("the image holds NaN or infinite pixels".into());
        }
        for (c, p) in self.film.data.iter_mut().zip(&img.data) {
            for k in 0..3 {
                c[k] += p[k];
                c[4 + k] += p[k] * p[k];
            }
            c[3] += 1.0;
            c[7] += 1.0;
        }
        self.add_pass_image(img);
        self.spp += spp;
        Ok(())
    }

    /// Counts one more pass whose image is `img`: its per-pixel values for the
    /// between-pass variances and its region means for the measured bias.
    fn add_pass_image(&mut self, img: &Image) {
        for ((s, q), p) in self
            .pass_sum
            .iter_mut()
            .zip(&mut self.pass_sq)
            .zip(&img.data)
        {
            let v = [p[0], p[1], p[2], luminance(*p)];
            for k in 0..4 {
                s[k] += v[k];
                q[k] += v[k] * v[k];
            }
        }
        self.regions.add(&region_means(
            img.data.iter().map(|p| luminance(*p)),
            self.width,
            self.height,
        ));
        self.passes += 1;
    }

    /// Per pixel, the between-pass variance of the mean of channel `k` (0–2: RGB, 3:
    /// luminance); needs 2 passes or more.
    fn between_pass(&self, k: usize) -> impl Iterator<Item = f64> + '_ {
        let p = f64::from(self.passes);
        self.pass_sum.iter().zip(&self.pass_sq).map(move |(s, q)| {
            let m = s[k] / p;
            ((q[k] / p - m * m).max(0.0) * p / (p - 1.0)) / p
        })
    }

    /// The image so far.
    pub fn image(&self) -> Image {
        Image {
            width: self.width,
            height: self.height,
            data: self.film.resolve(),
        }
    }

    /// Estimated variance of every pixel value: between passes when there are at least 2
    /// (unbiased for any sampler and filter, when the passes are independent), else from the
    /// samples of the one pass as if they were independent. That is an overestimate for a
    /// stratified sampler, where it measured 10× the true variance summed over a 64×48
    /// Cornell box at 16 spp (median pixel 3.9×).
    pub fn variance(&self) -> Image {
        let data = if self.passes >= 2 {
            let (r, g, b) = (
                self.between_pass(0),
                self.between_pass(1),
                self.between_pass(2),
            );
            r.zip(g).zip(b).map(|((r, g), b)| [r, g, b]).collect()
        } else {
            self.film.resolve_variance()
        };
        Image {
            width: self.width,
            height: self.height,
            data,
        }
    }

    /// Variance of every pixel's luminance: between passes (unbiased for any sampler and
    /// filter) when there are at least 2, else from the RGB variances assuming fully
    /// correlated channels (an upper bound).
    pub fn lum_variance(&self) -> Vec<f64> {
        if self.passes >= 2 {
            self.between_pass(3).collect()
        } else {
            self.film
                .resolve_variance()
                .iter()
                .map(|v| {
                    let sd = 0.2126 * v[0].sqrt() + 0.7152 * v[1].sqrt() + 0.0722 * v[2].sqrt();
                    sd * sd
                })
                .collect()
        }
    }

    /// The measured bias against `reference` (z-scores need [`crate::bias::MIN_PASSES_FOR_Z`] passes rendered
    /// since this accumulation was made or loaded).
    pub fn bias(&self, reference: &Reference) -> Bias {
        Bias::measure(&self.regions, reference)
    }

    /// This accumulation as a reference.
    pub fn reference(&self) -> Reference {
        Reference {
            image: self.image(),
            variance: self.variance(),
            lum_variance: self.lum_variance(),
        }
    }

    /// A warning naming `what` when samples were dropped (none otherwise).
    pub fn dropped_warning(&self, what: &str) -> Option<String> {
        (self.dropped > 0).then(|| {
            format!(
                "warning: {what}: {} of {} samples were NaN or infinite and were dropped",
                self.dropped, self.samples_taken
            )
        })
    }

    /// Writes a checkpoint (atomically: a temporary file, then a rename), tagged with `key`.
    pub fn save(&self, path: &Path, key: u64) -> Result<(), String> {
        let mut buf = Vec::with_capacity(16 + self.film.data.len() * 80);
        buf.extend_from_slice(MAGIC);
        for v in [
            key,
            self.width as u64,
            self.height as u64,
            u64::from(self.passes),
            self.spp,
        ] {
            buf.extend_from_slice(&v.to_le_bytes());
        }
        buf.extend_from_slice(&self.seconds.to_le_bytes());
        for c in &self.film.data {
            for v in c {
                buf.extend_from_slice(&v.to_le_bytes());
            }
        }
        for v in self.pass_sum.iter().chain(&self.pass_sq).flatten() {
            buf.extend_from_slice(&v.to_le_bytes());
        }
        let sum = checksum(&buf);
        buf.extend_from_slice(&sum.to_le_bytes());
        ocv_render::image::write_atomic(path, &buf)
    }

    /// Reads a checkpoint written by [`Accum::save`] with the same `key`; `Ok(None)` when
    /// the file is absent, and an error when it is damaged or belongs to other settings.
    pub fn load(path: &Path, key: u64) -> Result<Option<Self>, String> {
        let mut bytes = Vec::new();
        match std::fs::File::open(path) {
            Ok(mut f) => f
                .read_to_end(&mut bytes)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(format!("cannot read {}: {e}", path.display())),
        };
        let bad = |what: &str| {
            format!(
                "{}: {what}; delete it to start the reference again",
                path.display()
            )
        };
        if bytes.len() < HEADER + 8 || &bytes[..8] != MAGIC {
            return Err(bad("not an ocv checkpoint (or one of an older ocv)"));
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        let mut stored = [0u8; 8];
        stored.copy_from_slice(tail);
        if checksum(body) != u64::from_le_bytes(stored) {
            return Err(bad(
                "its checksum does not match (the file was changed or damaged)",
            ));
        }
        let word = |i: usize| {
            let mut b = [0u8; 8];
            b.copy_from_slice(&bytes[8 + 8 * i..16 + 8 * i]);
            u64::from_le_bytes(b)
        };
        if word(0) != key {
            return Err(bad("it was made for another scene or other settings"));
        }
        let (w, h) = (word(1), word(2));
        let n = w
            .checked_mul(h)
            .filter(|n| *n <= MAX_PIXELS)
            .ok_or_else(|| bad("its image size is impossible"))?;
        if (body.len() - HEADER) as u64 != n * 8 * 16 {
            return Err(bad("it is truncated or damaged"));
        }
        let (w, h) = (w as usize, h as usize);
        let mut vals = body[HEADER..].chunks_exact(8).map(|c| {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            f64::from_le_bytes(b)
        });
        let mut a = Self::new(w, h);
        a.passes = u32::try_from(word(3)).map_err(|_| bad("bad pass count"))?;
        a.spp = word(4);
        a.seconds = f64::from_bits(word(5));
        for c in &mut a.film.data {
            for v in c.iter_mut() {
                *v = vals.next().unwrap_or(f64::NAN);
            }
        }
        for v in a.pass_sum.iter_mut().chain(a.pass_sq.iter_mut()).flatten() {
            *v = vals.next().unwrap_or(f64::NAN);
        }
        let finite = a.film.data.iter().flatten().all(|v| v.is_finite())
            && a.pass_sum
                .iter()
                .chain(&a.pass_sq)
                .flatten()
                .all(|v| v.is_finite());
        if !finite || a.passes == 0 || a.spp < u64::from(a.passes) || !a.seconds.is_finite() {
            return Err(bad("it holds impossible values"));
        }
        Ok(Some(a))
    }
}

/// FNV-1a over the checkpoint's bytes: catches damage and edits, not forgery.
fn checksum(bytes: &[u8]) -> u64 {
    use ocv_render::scene::content::{fnv1a, FNV_START};
    fnv1a(FNV_START, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoints_round_trip_and_reject_other_keys() {
        let mut a = Accum::new(3, 2);
        a.film
            .splat(&ocv_render::film::Filter::Box, 1.5, 0.5, [1.0, 2.0, 3.0]);
        a.passes = 2;
        a.spp = 8;
        a.seconds = 1.25;
        a.pass_sum[1] = [1.0, 2.0, 3.0, 4.0];
        a.pass_sq[1] = [1.0, 4.0, 9.0, 9.0];
        let dir = std::env::temp_dir().join(format!("ocv-accum-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("c.bin");
        a.save(&p, 42).unwrap();
        let b = Accum::load(&p, 42).unwrap().unwrap();
        assert_eq!(b.image(), a.image());
        assert_eq!((b.passes, b.spp, b.seconds), (2, 8, 1.25));
        assert_eq!(b.lum_variance(), a.lum_variance());
        assert_eq!(b.variance(), a.variance());
        assert!(a.dropped_warning("x").is_none());
        let mut d = a.clone();
        (d.dropped, d.samples_taken) = (3, 40);
        assert_eq!(
            d.dropped_warning("ocv").as_deref(),
            Some("warning: ocv: 3 of 40 samples were NaN or infinite and were dropped")
        );
        assert!(Accum::load(&p, 43).unwrap_err().contains("other settings"));
        assert!(Accum::load(&dir.join("absent"), 42).unwrap().is_none());
        std::fs::write(&p, b"OCVACC03 short").unwrap();
        assert!(Accum::load(&p, 42).unwrap_err().contains("delete it"));
        // Each damage of the hostile run is refused, never used: a NaN written over
        // a film value, the pass count raised, a crafted header claiming 2^61 pixels.
        a.save(&p, 42).unwrap();
        let good = std::fs::read(&p).unwrap();
        let mut nan = good.clone();
        nan[HEADER..HEADER + 8].copy_from_slice(&f64::NAN.to_le_bytes());
        let mut passes = good.clone();
        passes[32..40].copy_from_slice(&1000u64.to_le_bytes());
        for (bytes, what) in [(nan, "checksum"), (passes, "checksum")] {
            std::fs::write(&p, &bytes).unwrap();
            assert!(Accum::load(&p, 42).unwrap_err().contains(what));
        }
        let mut crafted = good[..HEADER].to_vec();
        crafted[16..24].copy_from_slice(&(1u64 << 31).to_le_bytes());
        crafted[24..32].copy_from_slice(&(1u64 << 30).to_le_bytes());
        let sum = checksum(&crafted);
        crafted.extend_from_slice(&sum.to_le_bytes());
        std::fs::write(&p, &crafted).unwrap();
        assert!(Accum::load(&p, 42).unwrap_err().contains("impossible"));
        // A NaN with a matching checksum (a bug, not damage) is refused too.
        let mut a2 = a.clone();
        a2.pass_sq[0][3] = f64::NAN;
        a2.save(&p, 42).unwrap();
        assert!(Accum::load(&p, 42).unwrap_err().contains("impossible"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The fuzz target's seed checkpoints are valid (else fuzzing would never get past
    /// the checks; update them with the format).
    #[test]
    fn the_fuzz_seeds_load() {
        let seeds = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/seeds/checkpoint");
        // OCV_WRITE_FUZZ_SEEDS=1 writes them anew (after a format change): two passes of
        // small images, key 7.
        if std::env::var_os("OCV_WRITE_FUZZ_SEEDS").is_some() {
            for (name, w, h) in [("2x2.bin", 2, 2), ("1x3.bin", 1, 3)] {
                let mut a = Accum::new(w, h);
                for k in 0..2 {
                    let img = Image {
                        width: w,
                        height: h,
                        data: (0..w * h)
                            .map(|i| [0.1 * (i + k) as f64, 0.5, 1.0 + k as f64])
                            .collect(),
                    };
                    a.add_image(&img, 4).unwrap();
                }
                a.seconds = 0.5;
                a.save(&seeds.join(name), 7).unwrap();
            }
        }
        for (name, w, h) in [("2x2.bin", 2, 2), ("1x3.bin", 1, 3)] {
            let a = Accum::load(&seeds.join(name), 7).unwrap().unwrap();
            assert_eq!((a.width, a.height), (w, h), "{name}");
        }
    }

    #[test]
    fn between_pass_variance_of_luminance_and_of_each_channel() {
        let mut a = Accum::new(1, 1);
        // Passes (y, 2y, 0.5) for y = 1, 2, 3, one sample each: y's sample variance is 1,
        // the variance of the mean 1/3; each channel and the luminance scale with it.
        for y in [1.0, 2.0, 3.0] {
            a.add_image(
                &Image {
                    width: 1,
                    height: 1,
                    data: vec![[y, 2.0 * y, 0.5]],
                },
                1,
            )
            .unwrap();
        }
        assert!((a.lum_variance()[0] - (0.2126f64 + 2.0 * 0.7152).powi(2) / 3.0).abs() < 1e-12);
        let v = a.variance().data[0];
        assert!((v[0] - 1.0 / 3.0).abs() < 1e-12 && (v[1] - 4.0 / 3.0).abs() < 1e-12);
        assert_eq!(v[2], 0.0);
        assert_eq!(a.image().data[0], [2.0, 4.0, 0.5]);
        // One pass: the variance of its samples (here one sample, so 0).
        let mut one = Accum::new(1, 1);
        one.add_image(&a.image(), 1).unwrap();
        assert_eq!(one.variance().data[0], [0.0; 3]);
    }
}

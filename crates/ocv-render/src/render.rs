//! Rendering an image: 16×16 tiles in parallel (rayon), each sample's random numbers a
//! pure function of (seed, pixel, sample, dimension), tiles merged in a fixed order — so
//! the image is bit-identical for any thread count.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::film::Block;
use crate::image::Image;
use crate::integrator::Integrator;
use crate::math::Color;
use crate::sampler::SampleStreams;
use crate::scene::Scene;

/// Tile edge in pixels.
pub const TILE: usize = 16;

/// Tiles rendered between two additions to a pass's film: their blocks (about 1.6× the
/// pixels they cover, with the filter's margins) are alive together. Enough that the
/// threads rarely wait for a band's last tile.
const BAND: usize = 256;

/// What a render did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderStats {
    /// Camera samples taken.
    pub samples: u64,
    /// Samples whose radiance was NaN or infinite (dropped).
    pub invalid: u64,
    /// Tiles rendered (less than `tiles_total` when the render was cancelled).
    pub tiles_done: usize,
    /// Tiles of the image.
    pub tiles_total: usize,
}

/// Renders `scene` with `integrator` (prepared for it: [`Integrator::from_scene`] or
/// [`Integrator::build`]) and `threads` worker threads (0: all cores), reporting progress as
/// `(tiles done, tiles total)`. `stream` separates independent renders of one scene
/// (different random numbers with the same seed).
pub fn render(
    scene: &Scene,
    integrator: &Integrator,
    threads: usize,
    stream: u64,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Image, RenderStats), String> {
    render_with_variance(scene, integrator, threads, stream, progress).map(|r| (r.image, r.stats))
}

/// A rendered image with its per-pixel variance estimate.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// The image.
    pub image: Image,
    /// Estimated variance of every pixel value.
    pub variance: Image,
    /// The integrator's auxiliary outputs, by name (one value per pixel, NaN where none).
    pub aovs: Vec<(String, Vec<f64>)>,
    /// Counts.
    pub stats: RenderStats,
    /// The raw accumulated film (filter-weighted sums): renders of one scene with
    /// different streams add up with [`Block::add`] into one render of all their samples.
    pub film: Block,
}

/// [`render`], also returning the estimated variance of every pixel.
pub fn render_with_variance(
    scene: &Scene,
    integrator: &Integrator,
    threads: usize,
    stream: u64,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Rendered, String> {
    render_cancellable(
        scene,
        integrator,
        threads,
        stream,
        progress,
        &AtomicBool::new(false),
    )
}

/// [`render_with_variance`] that stops starting new tiles once `cancel` is set: the
/// result holds every tile finished so far (the others stay black), so an interrupted
/// long render keeps what it has.
pub fn render_cancellable(
    scene: &Scene,
    integrator: &Integrator,
    threads: usize,
    stream: u64,
    progress: &(dyn Fn(usize, usize) + Sync),
    cancel: &AtomicBool,
) -> Result<Rendered, String> {
    let pass = Pass::whole(scene.sampler.sample_count, stream, true);
    render_pass(scene, integrator, &pass, threads, progress, cancel)
}

/// Which samples one pass of a progressive render takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pass {
    /// Index of the first sample of the pass within its set of `count`.
    pub first: u32,
    /// Samples per pixel of this pass.
    pub spp: u32,
    /// Samples per pixel of the whole set (the stratified sampler stratifies over these):
    /// passes `first = 0, 1, …, count−1` of one stream together are exactly one render
    /// of `count` samples per pixel.
    pub count: u32,
    /// Random stream: passes with different streams are independent.
    pub stream: u64,
    /// Compute the integrator's auxiliary outputs (off: timings measure the radiance
    /// estimate alone).
    pub aov: bool,
    /// No later pass follows with this prepared integrator: what a pixel carries from one
    /// camera sample to the next (the pooled estimators' fits, the adaptive ones'
    /// weights) lives only while the pixel renders, in a fresh state of its own
    /// ([`Integrator::fresh_pixel_state`]), instead of in the plan's per-pixel states,
    /// which are then never allocated. The image is the same either way; a later pass
    /// would start from the plan's fresh states, not from this pass's fits.
    pub last: bool,
}

impl Pass {
    /// All `spp` samples of one set in one pass.
    pub fn whole(spp: u32, stream: u64, aov: bool) -> Self {
        Self {
            first: 0,
            spp,
            count: spp,
            stream,
            aov,
            last: false,
        }
    }

    /// [`Self::whole`] as the prepared integrator's only pass ([`Self::last`]): what
    /// `ocv render` and the Python bindings render.
    pub fn only(spp: u32, stream: u64, aov: bool) -> Self {
        Self {
            last: true,
            ..Self::whole(spp, stream, aov)
        }
    }
}

/// [`render_cancellable`] for one pass of a progressive render: the samples
/// `pass.first .. pass.first + pass.spp` of a `pass.count`-sample set. The
/// [`Rendered::film`]s of passes add up.
pub fn render_pass(
    scene: &Scene,
    integrator: &Integrator,
    pass: &Pass,
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
    cancel: &AtomicBool,
) -> Result<Rendered, String> {
    render_in_bands(scene, integrator, pass, threads, progress, cancel, BAND)
}

/// [`render_pass`] with `band` tiles between two additions to the film.
fn render_in_bands(
    scene: &Scene,
    integrator: &Integrator,
    pass: &Pass,
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
    cancel: &AtomicBool,
    band: usize,
) -> Result<Rendered, String> {
    if pass.spp == 0
        || pass
            .first
            .checked_add(pass.spp)
            .is_none_or(|e| e > pass.count)
    {
        return Err(format!(
            "a pass of samples {}..{} does not fit a set of {}",
            pass.first,
            u64::from(pass.first) + u64::from(pass.spp),
            pass.count
        ));
    }
    // The AOV names once per pass (they allocate); tiles only need their count.
    let aov_names = if pass.aov {
        integrator.aov_names()
    } else {
        Vec::new()
    };
    let k = aov_names.len();
    let (w, h) = (scene.film.width as usize, scene.film.height as usize);
    let tiles: Vec<(usize, usize)> = (0..h.div_ceil(TILE))
        .flat_map(|ty| (0..w.div_ceil(TILE)).map(move |tx| (tx, ty)))
        .collect();
    let done = AtomicUsize::new(0);
    let total = tiles.len();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("cannot start {threads} threads: {e}"))?;
    let mut film = Block::with_aov(0, 0, w, h, aov_names.len());
    let mut stats = RenderStats {
        samples: 0,
        invalid: 0,
        tiles_done: 0,
        tiles_total: total,
    };
    pool.install(|| {
        integrator.begin_pass(scene, pass.stream, cancel);
        // The tiles in bands of `band`, each band's blocks added to the film in tile order
        // (so the sums, and the image, are the same for any thread count), then handed to
        // the next band's tiles: a pass touches fresh memory for one band's blocks, not
        // for every tile's.
        let spare = std::sync::Mutex::new(Vec::<Block>::new());
        for band in tiles.chunks(band.max(1)) {
            // One tile per rayon job: rayon splits a range only a few times unless a part is
            // stolen, so a thread could run a part of 32–64 tiles alone while the other,
            // done, waited at the band's end (bunny, 2 threads: 1.30 → 1.16 s).
            let blocks: Vec<Option<(Block, RenderStats)>> = band
                .par_iter()
                .with_max_len(1)
                .map(|&(tx, ty)| {
                    if cancel.load(Ordering::Relaxed) {
                        return None;
                    }
                    let old = spare.lock().ok().and_then(|mut s| s.pop());
                    let r = render_tile(scene, integrator, (tx, ty), pass, k, old);
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                    Some(r)
                })
                .collect();
            let mut spare = spare.lock().unwrap_or_else(|e| e.into_inner());
            for (b, s) in blocks.into_iter().flatten() {
                film.add(&b);
                stats.samples += s.samples;
                stats.invalid += s.invalid;
                stats.tiles_done += 1;
                spare.push(b);
            }
        }
    });
    Ok(Rendered {
        image: Image {
            width: w,
            height: h,
            data: film.resolve(),
        },
        aovs: aov_names.into_iter().zip(film.resolve_aov()).collect(),
        variance: Image {
            width: w,
            height: h,
            data: film.resolve_variance(),
        },
        stats,
        film,
    })
}

/// Renders tile `(tx, ty)` of `pass` into a block (`old`'s storage, where given).
fn render_tile(
    scene: &Scene,
    integrator: &Integrator,
    (tx, ty): (usize, usize),
    pass: &Pass,
    k: usize,
    old: Option<Block>,
) -> (Block, RenderStats) {
    let (w, h) = (scene.film.width as usize, scene.film.height as usize);
    let filter = scene.film.filter;
    let margin = filter.radius().ceil() as usize + 1;
    let (x0, y0) = (tx * TILE, ty * TILE);
    let (x1, y1) = ((x0 + TILE).min(w), (y0 + TILE).min(h));
    let mut aov = vec![f64::NAN; k];
    let (bx, by) = (x0 as i64 - margin as i64, y0 as i64 - margin as i64);
    let (bw, bh) = (x1 - x0 + 2 * margin, y1 - y0 + 2 * margin);
    let mut block = match old {
        Some(b) => b.reuse(bx, by, bw, bh, k),
        None => Block::with_aov(bx, by, bw, bh, k),
    };
    let mut stats = RenderStats {
        samples: 0,
        invalid: 0,
        tiles_done: 1,
        tiles_total: 1,
    };
    let (fw, fh) = (w as f64, h as f64);
    let streams = SampleStreams::new(&crate::sampler::SamplerSpec {
        sample_count: pass.count,
        ..scene.sampler
    });
    // Deferred corrections (pixel-pooled estimators): a pixel's samples of the pass wait
    // for its slopes, then are completed and splatted in sample order.
    let d = integrator.deferred_controls();
    let mut slopes = vec![[0.0; 3]; d];
    // Per waiting sample: (px, py, radiance), and its controls and AOVs, flat.
    let mut waiting: Vec<(f64, f64, Color)> = Vec::new();
    let (mut controls, mut aovs) = (Vec::new(), Vec::new());
    let mut spare = None;
    for y in y0..y1 {
        for x in x0..x1 {
            let pixel = (y * w + x) as u64;
            // A last pass gives the pixel a fresh state of its own (the tile's previous
            // pixel's, cleared: no allocation per pixel); otherwise the plan's, held over
            // the pixel's samples of the pass (one lock, not one per sample).
            let mut own = if pass.last {
                spare.take().or_else(|| integrator.fresh_pixel_state())
            } else {
                None
            };
            let mut memory = if own.is_none() {
                integrator.pixel_memory(pixel)
            } else {
                None
            };
            for s in pass.first..pass.first + pass.spp {
                let mut sampler = streams.stream(pixel, s, pass.stream);
                let u = sampler.next_2d();
                let (px, py) = (x as f64 + u[0], y as f64 + u[1]);
                let ray = scene.camera.ray(px / fw, py / fh);
                aov.fill(f64::NAN);
                stats.samples += 1;
                // (With no deferred controls, `controls` stays empty.)
                let at = controls.len();
                controls.resize(at + d, 0.0);
                let l = integrator.li_pixel(
                    scene,
                    &ray,
                    &mut sampler,
                    &mut aov,
                    &mut controls[at..],
                    own.as_mut().or(memory.as_deref_mut()),
                );
                if d == 0 {
                    splat(&mut block, &filter, px, py, l, &aov, &mut stats);
                } else {
                    waiting.push((px, py, l));
                    aovs.extend_from_slice(&aov);
                }
            }
            if d > 0 {
                match own.as_mut().or(memory.as_deref_mut()) {
                    Some(state) => integrator.pixel_slopes(state, &mut slopes),
                    None => slopes.fill([0.0; 3]),
                }
                drop(memory);
                for (i, (px, py, mut l)) in waiting.drain(..).enumerate() {
                    for (b, c) in slopes.iter().zip(&controls[i * d..(i + 1) * d]) {
                        l += Color::from_array(*b) * *c;
                    }
                    let aov = &aovs[i * k..(i + 1) * k];
                    splat(&mut block, &filter, px, py, l, aov, &mut stats);
                }
                controls.clear();
                aovs.clear();
            }
            if let Some(mut state) = own {
                state.clear();
                spare = Some(state);
            }
        }
    }
    (block, stats)
}

/// Splats one sample's radiance (and its AOVs when all are finite); a non-finite radiance
/// is dropped and counted.
fn splat(
    block: &mut Block,
    filter: &crate::film::Filter,
    px: f64,
    py: f64,
    l: Color,
    aov: &[f64],
    stats: &mut RenderStats,
) {
    if !l.is_finite() {
        stats.invalid += 1;
        return;
    }
    block.splat(filter, px, py, l.to_array());
    if !aov.is_empty() && aov.iter().all(|a| a.is_finite()) {
        block.splat_aov(filter, px, py, aov);
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code: a failure is a test failure")]

    use super::*;

    /// Rendering in bands, with each band's blocks reused by the next (edge tiles of other
    /// sizes among them), gives the film of one band holding every tile, bit for bit, for
    /// any thread count; and the AOVs too.
    #[test]
    fn bands_give_the_film_of_one_band() {
        // The built-in veach-plates at 21 × 15 tiles (the last column and row narrower),
        // one sample per pixel, a Gaussian filter's wide margins; its `dms` integrator
        // with `ocv` writes AOVs (the fitted coefficients).
        let opts = crate::scene::LoadOptions {
            width: Some(329),
            height: Some(233),
            spp: Some(1),
            filter: Some(crate::film::Filter::Gaussian { stddev: 0.5 }),
            integrator: Some((
                "dms".into(),
                vec![
                    ("estimator".into(), "ocv".into()),
                    ("spe".into(), "2".into()),
                ],
            )),
            ..Default::default()
        };
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenes/builtin/veach-plates.xml");
        let scene = crate::scene::load_file(&file, &opts).unwrap();
        let integrator = Integrator::from_scene(&scene).unwrap();
        let pass = Pass::whole(1, 7, true);
        let cancel = AtomicBool::new(false);
        let run = |threads, band| {
            render_in_bands(
                &scene,
                &integrator,
                &pass,
                threads,
                &|_, _| {},
                &cancel,
                band,
            )
            .unwrap()
        };
        let one = run(1, usize::MAX);
        assert_eq!(one.stats.tiles_done, 21 * 15);
        assert!(one.film.data.iter().filter(|c| c[0] > 0.0).count() > 329 * 233 / 2);
        assert!(!one.film.aov.is_empty());
        let bits = |b: &Block| -> Vec<u64> {
            b.data
                .iter()
                .flatten()
                .chain(&b.aov)
                .map(|v| v.to_bits())
                .collect()
        };
        for (threads, band) in [(1, 7), (2, 7), (3, 50), (2, BAND)] {
            let r = run(threads, band);
            assert_eq!(r.stats.tiles_done, 21 * 15);
            assert!(
                bits(&r.film) == bits(&one.film),
                "{threads} threads, bands of {band}"
            );
        }
    }
}

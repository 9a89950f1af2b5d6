//! Where render passes run: in this process ([`Local`]) or on other machines (an
//! [`Executor`] that sends each [`Job`] elsewhere, e.g. the Ray executor of the Python
//! package). Comparisons, sweeps and references hand their passes to an executor and add
//! the returned films into their accumulations in the order the passes were planned, so
//! the numbers do not depend on where or in which order the passes ran: a pass is a pure
//! function of (scene, integrator, samples, random stream), and the accumulation adds
//! the same films in the same order.
//!
//! A job travels as JSON ([`Job::to_json`]): what to build (a [`Work`]), the pass, the
//! worker's thread count and two fingerprints (the scene's content hash and a hash of the
//! built integrator's settings), which the worker checks before it renders so that a node
//! with other files or another `ocv` version fails loudly instead of adding wrong
//! numbers. Its answer travels as bytes ([`PassOutput::to_bytes`]): the pass's raw film,
//! bit-exact.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use ocv_render::film::Block;
use ocv_render::integrator::{DmsSettings, Integrator};
use ocv_render::render::{render_pass, Pass};
use ocv_render::scene::content::{fnv1a, FNV_START};
use ocv_render::scene::Scene;
use serde::{Deserialize, Serialize};

use crate::method::Method;
use crate::variant::dms_with;

/// Names the job format; a worker refuses any other.
pub const JOB_FORMAT: &str = "ocv-job-1";
/// The first bytes of a [`PassOutput`].
const OUTPUT_MAGIC: &[u8; 8] = b"OCVPASS1";

/// What a pass renders with: enough for a worker holding the same scene to build the same
/// integrator.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum Work {
    /// A comparison's method ([`Method::parse`] of its label) at default samples per
    /// estimate `spe`.
    Method {
        /// The method as written (`ocv@spe=8`).
        label: String,
        /// Samples per estimate of methods that set none.
        spe: u32,
    },
    /// A reference pass: balance MIS at `spe` samples per estimate.
    Reference {
        /// Samples per estimate.
        spe: u32,
    },
}

impl Work {
    /// Builds the integrator for `scene` with the shared `dms` settings `base`.
    pub fn build(&self, scene: &Scene, base: &DmsSettings) -> Result<Integrator, String> {
        match self {
            Self::Method { label, spe } => Method::parse(label)?.build(scene, base, *spe),
            Self::Reference { spe } => {
                let mis = ocv_estimators::registry::lookup("mis")?;
                dms_with(scene, base, mis, Some(*spe))
            }
        }
    }
}

/// A hash of an integrator's settings as built (before it renders anything), to check
/// that a worker built the same one: its `Debug` text without what differs between
/// processes ([`strip_process_values`]).
pub fn fingerprint(integrator: &Integrator) -> u64 {
    fnv1a(
        FNV_START,
        strip_process_values(&format!("{integrator:?}")).as_bytes(),
    )
}

/// `text` with the values that belong to one process replaced by `_`: the number of every
/// `id: N` field (a prepared plan's identity) and every hexadecimal `0x…` (a function
/// pointer's address, e.g. an estimator's constructor).
fn strip_process_values(text: &str) -> String {
    let b = text.as_bytes();
    let word = |i: usize| i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
    let run = |from: usize, hex: bool| {
        b[from..]
            .iter()
            .take_while(|c| {
                if hex {
                    c.is_ascii_hexdigit()
                } else {
                    c.is_ascii_digit()
                }
            })
            .count()
    };
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let mut kept = 0;
    while i < b.len() {
        let (skip, hex) = if b[i..].starts_with(b"id: ") && !word(i) {
            (4, false)
        } else if b[i..].starts_with(b"0x") && !word(i) {
            (2, true)
        } else {
            i += 1;
            continue;
        };
        let n = run(i + skip, hex);
        if n == 0 {
            i += skip;
            continue;
        }
        out.push_str(&text[kept..i + skip]);
        out.push('_');
        i += skip + n;
        kept = i;
    }
    out.push_str(&text[kept..]);
    out
}

/// A new chain identity (see [`Job::chain`]), unique in this process.
pub fn new_chain() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// One pass to render.
#[derive(Debug, Clone)]
pub struct Job {
    /// What it renders with.
    pub work: Work,
    /// The integrator `work` builds here (local executors render with it).
    pub integrator: Arc<Integrator>,
    /// [`fingerprint`] of `integrator`.
    pub fingerprint: u64,
    /// The samples.
    pub pass: Pass,
    /// The jobs of one chain must be rendered in order by one integrator (a worker keeps
    /// it between them): a pooled or adaptive estimator carries what it learnt from one
    /// pass into the next, so its passes are not independent. `None`: an independent pass
    /// (a reference's balance MIS), rendered anywhere.
    pub chain: Option<u64>,
}

impl Job {
    /// The job as a worker receives it: `context` says how to load the scene (the worker
    /// parses it), `scene_hash` is the scene's content hash, `threads` the worker's
    /// render threads (0: all its cores).
    pub fn to_json(&self, context: &[String], scene_hash: u64, threads: usize) -> String {
        let w = WireJob {
            format: JOB_FORMAT.to_string(),
            context: context.to_vec(),
            scene_hash: format!("{scene_hash:016x}"),
            fingerprint: format!("{:016x}", self.fingerprint),
            work: self.work.clone(),
            pass: WirePass::from(&self.pass),
            chain: self.chain,
            threads,
        };
        // A plain struct of strings and numbers always serialises.
        serde_json::to_string(&w).unwrap_or_default()
    }
}

/// A job as it travels.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WireJob {
    /// [`JOB_FORMAT`].
    pub format: String,
    /// How to load the scene (for the worker's own parser).
    pub context: Vec<String>,
    /// The scene's content hash, hexadecimal.
    pub scene_hash: String,
    /// The integrator's [`fingerprint`], hexadecimal.
    pub fingerprint: String,
    /// What to build.
    pub work: Work,
    /// The samples.
    pub pass: WirePass,
    /// See [`Job::chain`].
    pub chain: Option<u64>,
    /// Render threads (0: all cores).
    pub threads: usize,
}

/// [`Pass`] as it travels.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct WirePass {
    /// See [`Pass::first`].
    pub first: u32,
    /// See [`Pass::spp`].
    pub spp: u32,
    /// See [`Pass::count`].
    pub count: u32,
    /// See [`Pass::stream`].
    pub stream: u64,
}

impl From<&Pass> for WirePass {
    fn from(p: &Pass) -> Self {
        Self {
            first: p.first,
            spp: p.spp,
            count: p.count,
            stream: p.stream,
        }
    }
}

impl From<WirePass> for Pass {
    fn from(p: WirePass) -> Self {
        Self {
            first: p.first,
            spp: p.spp,
            count: p.count,
            stream: p.stream,
            aov: false,
            last: false,
        }
    }
}

impl WireJob {
    /// Parses a job, refusing other formats.
    pub fn parse(text: &str) -> Result<Self, String> {
        let j: Self = serde_json::from_str(text).map_err(|e| format!("not an ocv job ({e})"))?;
        if j.format != JOB_FORMAT {
            return Err(format!(
                "a job of format \"{}\" reached a worker that reads \"{JOB_FORMAT}\": every node needs the same ocv version",
                j.format
            ));
        }
        Ok(j)
    }

    /// Renders the job with `scene` and the integrator its work builds (`integrator`,
    /// already built), after checking both fingerprints.
    pub fn render(
        &self,
        scene: &Scene,
        integrator: &Integrator,
        cancel: &AtomicBool,
    ) -> Result<PassOutput, String> {
        let hash = format!("{:016x}", scene.content_hash);
        if hash != self.scene_hash {
            return Err(format!(
                "the scene {} on this worker is not the driver's (content hash {hash}, the driver's {}): every node needs the same scene files at the same path",
                scene.path.display(),
                self.scene_hash
            ));
        }
        let fp = format!("{:016x}", fingerprint(integrator));
        if fp != self.fingerprint {
            return Err(format!(
                "{:?} builds another integrator on this worker than on the driver (fingerprint {fp}, the driver's {}): every node needs the same ocv version",
                self.work, self.fingerprint
            ));
        }
        match render_local(
            scene,
            integrator,
            &Pass::from(self.pass),
            self.threads,
            &|_, _| {},
            cancel,
        )? {
            Some(out) => Ok(out),
            None => Err("interrupted".into()),
        }
    }
}

/// What a rendered pass gives back.
#[derive(Debug, Clone)]
pub struct PassOutput {
    /// The pass's raw film (filter-weighted sums), the whole image.
    pub film: Block,
    /// Render seconds.
    pub seconds: f64,
    /// Camera samples taken.
    pub samples: u64,
    /// Of them, those whose radiance was NaN or infinite (dropped).
    pub invalid: u64,
}

impl PassOutput {
    /// Bit-exact bytes: magic, x0, y0, width, height, samples, invalid, seconds, then the
    /// film's cells (little-endian).
    pub fn to_bytes(&self) -> Vec<u8> {
        let f = &self.film;
        let mut b = Vec::with_capacity(64 + f.data.len() * 64);
        b.extend_from_slice(OUTPUT_MAGIC);
        for v in [
            f.x0 as u64,
            f.y0 as u64,
            f.w as u64,
            f.h as u64,
            self.samples,
            self.invalid,
        ] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&self.seconds.to_le_bytes());
        for c in &f.data {
            for v in c {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        b
    }

    /// Reads [`PassOutput::to_bytes`]; an error for anything else.
    pub fn from_bytes(b: &[u8]) -> Result<Self, String> {
        const HEAD: usize = 8 + 7 * 8;
        if b.len() < HEAD || &b[..8] != OUTPUT_MAGIC {
            return Err("a worker's answer is not an ocv pass (another ocv version?)".into());
        }
        let word = |i: usize| {
            let mut w = [0u8; 8];
            w.copy_from_slice(&b[8 + 8 * i..16 + 8 * i]);
            w
        };
        let (x0, y0) = (
            u64::from_le_bytes(word(0)) as i64,
            u64::from_le_bytes(word(1)) as i64,
        );
        let (w, h) = (u64::from_le_bytes(word(2)), u64::from_le_bytes(word(3)));
        let cells = w
            .checked_mul(h)
            .filter(|n| (b.len() - HEAD) as u64 == n * 64)
            .ok_or("a worker's answer has the wrong length for its image size")?
            as usize;
        let mut film = Block::new(x0, y0, w as usize, h as usize);
        for (k, c) in film.data.iter_mut().enumerate().take(cells) {
            for (j, v) in c.iter_mut().enumerate() {
                let o = HEAD + (k * 8 + j) * 8;
                let mut x = [0u8; 8];
                x.copy_from_slice(&b[o..o + 8]);
                *v = f64::from_le_bytes(x);
            }
        }
        Ok(Self {
            film,
            seconds: f64::from_le_bytes(word(6)),
            samples: u64::from_le_bytes(word(4)),
            invalid: u64::from_le_bytes(word(5)),
        })
    }
}

/// Renders one pass here; `None` when `cancel` stopped it.
pub fn render_local(
    scene: &Scene,
    integrator: &Integrator,
    pass: &Pass,
    threads: usize,
    tiles: &(dyn Fn(usize, usize) + Sync),
    cancel: &AtomicBool,
) -> Result<Option<PassOutput>, String> {
    let t = Instant::now();
    let r = render_pass(scene, integrator, pass, threads, tiles, cancel)?;
    let seconds = t.elapsed().as_secs_f64();
    if r.stats.tiles_done < r.stats.tiles_total {
        return Ok(None);
    }
    Ok(Some(PassOutput {
        film: r.film,
        seconds,
        samples: r.stats.samples,
        invalid: r.stats.invalid,
    }))
}

/// What an executor tells its caller.
#[derive(Debug)]
pub enum Event {
    /// Job `i` is the next one awaited (locally: it starts rendering).
    Started(usize),
    /// Job `i` finished with this output.
    Done(usize, PassOutput),
}

/// Runs passes somewhere.
pub trait Executor: Sync {
    /// Renders `jobs`, calling `on` with [`Event::Started`] and then [`Event::Done`] for
    /// every job **in the order given** (whatever order they ran in). `tiles` gets a local
    /// render's `(tiles done, tiles total)`. Returns false when cancelled before all were
    /// done (the jobs before that were all delivered).
    fn run(
        &self,
        jobs: &[Job],
        tiles: &(dyn Fn(usize, usize) + Sync),
        on: &mut dyn FnMut(Event) -> Result<(), String>,
    ) -> Result<bool, String>;
}

/// Renders the jobs here, one after another, each with `threads` threads (0: all cores).
pub struct Local<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Threads.
    pub threads: usize,
    /// Stops after the tile in flight.
    pub cancel: &'a AtomicBool,
}

impl Executor for Local<'_> {
    fn run(
        &self,
        jobs: &[Job],
        tiles: &(dyn Fn(usize, usize) + Sync),
        on: &mut dyn FnMut(Event) -> Result<(), String>,
    ) -> Result<bool, String> {
        for (i, job) in jobs.iter().enumerate() {
            on(Event::Started(i))?;
            match render_local(
                self.scene,
                &job.integrator,
                &job.pass,
                self.threads,
                tiles,
                self.cancel,
            )? {
                Some(out) => on(Event::Done(i, out))?,
                None => return Ok(false),
            }
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_round_trip_bit_exactly_and_damage_is_refused() {
        let mut film = Block::new(0, 0, 3, 2);
        for (k, c) in film.data.iter_mut().enumerate() {
            for (j, v) in c.iter_mut().enumerate() {
                *v = (k * 8 + j) as f64 * 0.1 + 1e-300;
            }
        }
        let o = PassOutput {
            film,
            seconds: 1.25,
            samples: 7,
            invalid: 1,
        };
        let b = o.to_bytes();
        let r = PassOutput::from_bytes(&b).expect("round trip");
        assert_eq!(r.film.data, o.film.data);
        assert_eq!((r.film.w, r.film.h, r.samples, r.invalid), (3, 2, 7, 1));
        assert_eq!(r.seconds, 1.25);
        assert!(PassOutput::from_bytes(&b[..b.len() - 1]).is_err());
        let mut bad = b.clone();
        bad[0] = b'X';
        assert!(PassOutput::from_bytes(&bad).is_err());
        assert!(PassOutput::from_bytes(&[]).is_err());
    }

    #[test]
    fn fingerprints_ignore_process_values_only() {
        let strip = strip_process_values;
        assert_eq!(strip("Plan { id: 17, x: 2 }"), "Plan { id: _, x: 2 }");
        assert_eq!(strip("grid: 3, id: 4"), "grid: 3, id: _");
        assert_eq!(strip("uid: 5"), "uid: 5");
        assert_eq!(strip("id: x"), "id: x");
        assert_eq!(
            strip("kind: 0x0000555595b54c80, w: 0.5"),
            "kind: 0x_, w: 0.5"
        );
        assert_eq!(strip("a0x12 0x"), "a0x12 0x");
        assert_eq!(strip("name: \"é\", id: 3é"), "name: \"é\", id: _é");
    }

    #[test]
    fn jobs_of_another_format_are_refused() {
        let j = r#"{"format":"ocv-job-0","context":[],"scene_hash":"0","fingerprint":"0","work":{"Reference":{"spe":1}},"pass":{"first":0,"spp":1,"count":1,"stream":0},"chain":null,"threads":1}"#;
        let e = WireJob::parse(j).expect_err("old format");
        assert!(e.contains("same ocv version"), "{e}");
        assert!(WireJob::parse("{").is_err());
        let ok = j.replace("ocv-job-0", JOB_FORMAT);
        assert!(WireJob::parse(&ok).is_ok());
    }
}

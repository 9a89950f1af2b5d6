//! Mitsuba 3's side of a cross-check, recorded: the per-pixel mean and variance of the
//! mean of its K renders, kept in `tests/peer_record/data/` under a key of everything that
//! decides them — Mitsuba's and Dr.Jit's versions, `tools/mitsuba_render.py`'s bytes, the
//! scene's content hash (its XML, includes, meshes and images) and the whole command line
//! (integrator, parameters, spp, size, seeds, variant, filter). A recording is used only
//! when its key matches; otherwise (or with `OCV_PEER_RERENDER=1`) Mitsuba renders again
//! and the recording is rewritten, to be committed. `ocv`'s side is rendered every run.
//!
//! The same Mitsuba command asked for twice in one run (several of our estimators against
//! one peer image) is rendered once.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex, OnceLock};

use ocv_render::image::{write_atomic, Image};
use ocv_render::scene::content::{fnv1a, FNV_START};

/// Bumped when what a recording holds, or how it is computed, changes.
const FORMAT: &str = "ocv-peer-record-1";

/// Per-pixel means and variances of the mean, one `[r, g, b]` per pixel.
pub type Stats = (Vec<[f64; 3]>, Vec<[f64; 3]>);

/// Per pixel and channel: the mean of `images` and the variance of that mean.
pub fn stats(images: &[Image]) -> Stats {
    let n = images[0].data.len();
    let k = images.len() as f64;
    let mut mean = vec![[0.0; 3]; n];
    let mut var = vec![[0.0; 3]; n];
    for i in 0..n {
        for c in 0..3 {
            let m = images.iter().map(|im| im.data[i][c]).sum::<f64>() / k;
            let v = images
                .iter()
                .map(|im| (im.data[i][c] - m).powi(2))
                .sum::<f64>()
                / (k - 1.0);
            mean[i][c] = m;
            var[i][c] = v / k;
        }
    }
    (mean, var)
}

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/peer_record/data")
}

/// Mitsuba's and Dr.Jit's versions as the peer's Python reports them.
fn versions(py: &Path) -> Result<String, String> {
    static V: OnceLock<Result<String, String>> = OnceLock::new();
    V.get_or_init(|| {
        let out = Command::new(py)
            .args([
                "-c",
                "import mitsuba, drjit; print(mitsuba.__version__, drjit.__version__)",
            ])
            .output()
            .map_err(|e| format!("cannot run {}: {e}", py.display()))?;
        if !out.status.success() {
            return Err(format!(
                "{} cannot import mitsuba: {}",
                py.display(),
                String::from_utf8_lossy(&out.stderr)
            ));
        }
        Ok(String::from_utf8_lossy(&out.stdout).trim().to_string())
    })
    .clone()
}

/// The key of Mitsuba's render of a scene with content hash `content` and `args`.
fn key(versions: &str, script: &[u8], content: u64, args: &[String]) -> u64 {
    let mut h = fnv1a(FNV_START, FORMAT.as_bytes());
    for part in [versions.as_bytes(), script, &content.to_le_bytes()] {
        h = fnv1a(h, &(part.len() as u64).to_le_bytes());
        h = fnv1a(h, part);
    }
    for a in args {
        h = fnv1a(h, &(a.len() as u64).to_le_bytes());
        h = fnv1a(h, a.as_bytes());
    }
    h
}

/// The recording's file: named after the scene and the command, so that one command has
/// one file (rewritten when its key changes).
fn file_name(scene: &Path, args: &[String]) -> String {
    let stem = scene
        .file_stem()
        .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned());
    let parent = scene
        .parent()
        .and_then(Path::file_name)
        .map_or(String::new(), |s| s.to_string_lossy().into_owned());
    let mut name = format!("{parent}-{stem}");
    // The size and the seeds are the same for every case (and are in the key).
    let mut skip = false;
    for a in args {
        if std::mem::take(&mut skip) {
            continue;
        }
        if ["--width", "--height", "--seeds"].contains(&a.as_str()) {
            skip = true;
            continue;
        }
        name.push('-');
        name.push_str(a.trim_start_matches('-'));
    }
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._=".contains(c) {
                c
            } else {
                '-'
            }
        })
        .collect();
    format!("{clean}.peer")
}

fn write(path: &Path, key: u64, w: usize, h: usize, s: &Stats) -> Result<(), String> {
    let mut bytes = format!("{FORMAT}\n{key:016x}\n{w} {h}\n").into_bytes();
    for plane in [&s.0, &s.1] {
        for p in plane {
            for v in p {
                bytes.extend_from_slice(&(*v as f32).to_le_bytes());
            }
        }
    }
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    write_atomic(path, &bytes)
}

/// The recording at `path` when its key is `key` and its size `w`×`h`.
fn read(path: &Path, key: u64, w: usize, h: usize) -> Option<Stats> {
    let bytes = std::fs::read(path).ok()?;
    let header = format!("{FORMAT}\n{key:016x}\n{w} {h}\n");
    let body = bytes.strip_prefix(header.as_bytes())?;
    let n = w * h;
    if body.len() != n * 3 * 2 * 4 {
        return None;
    }
    let mut vals = body
        .chunks_exact(4)
        .map(|b| f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])));
    let mut plane = || -> Vec<[f64; 3]> {
        (0..n)
            .map(|_| {
                let mut p = [0.0; 3];
                for v in &mut p {
                    *v = vals.next().unwrap_or(f64::NAN);
                }
                p
            })
            .collect()
    };
    let mean = plane();
    let var = plane();
    Some((mean, var))
}

/// Mitsuba's per-pixel mean and variance of the mean for `scene` (content hash `content`)
/// rendered by `tools/mitsuba_render.py` with `args` (no output; one EXR per seed of
/// `seeds`, each `w`×`h`), from the recording when its key matches, else rendered now
/// in `tmp` and recorded.
#[allow(
    clippy::too_many_arguments,
    reason = "one peer render's inputs, passed through"
)]
pub fn peer_stats(
    py: &Path,
    script: &Path,
    scene: &Path,
    content: u64,
    args: &[String],
    seeds: usize,
    (w, h): (usize, usize),
    tmp: &Path,
    label: &str,
) -> Result<Arc<Stats>, String> {
    static RUN: OnceLock<Mutex<HashMap<u64, Arc<Stats>>>> = OnceLock::new();
    let versions = versions(py)?;
    let script_bytes =
        std::fs::read(script).map_err(|e| format!("cannot read {}: {e}", script.display()))?;
    let k = key(&versions, &script_bytes, content, args);
    let run = RUN.get_or_init(Mutex::default);
    if let Some(s) = run.lock().map_err(|e| e.to_string())?.get(&k) {
        return Ok(Arc::clone(s));
    }
    let path = data_dir().join(file_name(scene, args));
    let rerender = std::env::var("OCV_PEER_RERENDER").is_ok_and(|v| v == "1");
    if !rerender {
        if let Some(s) = read(&path, k, w, h) {
            println!("{label:10} Mitsuba ({versions}) from {}", path.display());
            let s = Arc::new(s);
            run.lock()
                .map_err(|e| e.to_string())?
                .insert(k, Arc::clone(&s));
            return Ok(s);
        }
    }
    let out = tmp.join(format!("{label}.exr"));
    let status = Command::new(py)
        .arg(script)
        .arg(scene)
        .args(args)
        .args(["-o", out.to_str().unwrap_or("out.exr")])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", py.display()))?;
    if !status.status.success() {
        return Err(format!(
            "Mitsuba failed on {label}:\n{}",
            String::from_utf8_lossy(&status.stderr)
        ));
    }
    let theirs: Vec<Image> = (0..seeds)
        .map(|s| Image::read_exr(&tmp.join(format!("{label}_{s}.exr"))))
        .collect::<Result<_, _>>()?;
    if theirs.iter().any(|im| im.width != w || im.height != h) {
        return Err(format!("{label}: Mitsuba's images are not {w}×{h}"));
    }
    let s = Arc::new(stats(&theirs));
    match write(&path, k, w, h, &s) {
        Ok(()) => println!(
            "{label:10} Mitsuba ({versions}) rendered; recorded in {} (commit it)",
            path.display()
        ),
        Err(e) => println!(
            "{label:10} Mitsuba ({versions}) rendered; not recorded in {}: {e}",
            path.display()
        ),
    }
    run.lock()
        .map_err(|e| e.to_string())?
        .insert(k, Arc::clone(&s));
    Ok(s)
}

#[test]
fn a_recording_reads_back_only_under_its_own_key_and_size() {
    let dir = std::env::temp_dir().join(format!("ocv-peer-record-{}", std::process::id()));
    let path = dir.join("x.peer");
    let s: Stats = (
        vec![[0.25, 1.5, -3.0], [1e-3, 7.0, 0.0]],
        vec![[1e-9, 2e-6, 0.5], [0.0, 1e-12, 3.0]],
    );
    write(&path, 42, 2, 1, &s).unwrap();
    let back = read(&path, 42, 2, 1).unwrap();
    for (a, b) in [(&s.0, &back.0), (&s.1, &back.1)] {
        for (p, q) in a.iter().zip(b) {
            for c in 0..3 {
                assert!((p[c] - q[c]).abs() <= 1e-7 * p[c].abs(), "{p:?} {q:?}");
            }
        }
    }
    assert!(read(&path, 43, 2, 1).is_none(), "another key");
    assert!(read(&path, 42, 1, 2).is_none(), "another size");
    let _ = std::fs::remove_dir_all(&dir);
    // Every input changes the key.
    let args = vec!["--spp".to_string(), "64".to_string()];
    let k = key("3.7.1 1.1.0", b"script", 7, &args);
    assert_ne!(k, key("3.7.2 1.1.0", b"script", 7, &args));
    assert_ne!(k, key("3.7.1 1.1.0", b"script!", 7, &args));
    assert_ne!(k, key("3.7.1 1.1.0", b"script", 8, &args));
    assert_ne!(
        k,
        key(
            "3.7.1 1.1.0",
            b"script",
            7,
            &["--spp".to_string(), "65".to_string()]
        )
    );
    assert_ne!(
        k,
        key(
            "3.7.1 1.1.0",
            b"script",
            7,
            &["--spp6".to_string(), "4".to_string()]
        )
    );
}

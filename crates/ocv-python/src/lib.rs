//! `ocv._ocv`: the native half of the `ocv` Python package (`python/ocv`), built by maturin
//! as an abi3 wheel. Each function is a thin conversion between NumPy arrays and the Rust
//! crates; the Python half (`python/ocv/__init__.py`) gives them their documented,
//! keyword-friendly signatures. The GIL is released while rendering and estimating.

mod cluster;

use std::collections::HashMap;
use std::path::Path;

use numpy::{
    PyArray1, PyArrayMethods, PyReadonlyArray2, PyReadonlyArray3, PyReadonlyArray4,
    PyUntypedArrayMethods,
};
use ocv_estimators::pooled::{apply_slopes, Pool};
use ocv_estimators::registry::lookup;
use ocv_estimators::{Estimator, EstimatorOptions, MixtureLayout, OcvOptions, Sample};
use ocv_eval::score::{reference_from, score, ScoreSettings};
use ocv_render::image::Image;
use ocv_render::integrator::Integrator;
use ocv_render::render::{render_pass, Pass};
use ocv_render::scene::{load_file, LoadOptions};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// An (H, W, 3) float32 array of an image.
fn image_array<'py>(py: Python<'py>, img: &Image) -> PyResult<Bound<'py, PyAny>> {
    let v: Vec<f32> = img.data.iter().flat_map(|p| p.map(|c| c as f32)).collect();
    Ok(PyArray1::from_vec(py, v)
        .reshape([img.height, img.width, 3])?
        .into_any())
}

/// An image from an (H, W, 3) array.
fn array_image(a: &PyReadonlyArray3<'_, f64>, what: &str) -> PyResult<Image> {
    let s = a.shape();
    if s[2] != 3 {
        return Err(err(format!(
            "{what} must have shape (height, width, 3), got {s:?}"
        )));
    }
    let v = a.as_array();
    let data = (0..s[0] * s[1])
        .map(|i| {
            let (y, x) = (i / s[1], i % s[1]);
            [v[[y, x, 0]], v[[y, x, 1]], v[[y, x, 2]]]
        })
        .collect();
    Ok(Image {
        width: s[1],
        height: s[0],
        data,
    })
}

/// The images of a (K, H, W, 3) array of K renders (`what` names it in errors).
fn render_set(a: &PyReadonlyArray4<'_, f64>, what: &str) -> PyResult<Vec<Image>> {
    let s = a.shape();
    if s[3] != 3 {
        return Err(err(format!(
            "{what} must have shape (renders, height, width, 3), got {s:?}"
        )));
    }
    let a = a.as_array();
    Ok((0..s[0])
        .map(|k| Image {
            width: s[2],
            height: s[1],
            data: (0..s[1] * s[2])
                .map(|i| {
                    let (y, x) = (i / s[2], i % s[2]);
                    [a[[k, y, x, 0]], a[[k, y, x, 1]], a[[k, y, x, 2]]]
                })
                .collect(),
        })
        .collect())
}

/// What [`render`] returns: image, variance, {aov name: (H, W) array}.
type Rendered<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    HashMap<String, Bound<'py, PyAny>>,
);

/// Renders a scene file; returns (image, variance, {aov name: (H, W) array}).
#[pyfunction]
#[pyo3(signature = (path, integrator, params, defines, spp, width, height, seed, threads))]
#[allow(clippy::too_many_arguments)]
fn render<'py>(
    py: Python<'py>,
    path: &str,
    integrator: Option<String>,
    params: Vec<(String, String)>,
    defines: Vec<(String, String)>,
    spp: Option<u32>,
    width: Option<u32>,
    height: Option<u32>,
    seed: Option<u64>,
    threads: usize,
) -> PyResult<Rendered<'py>> {
    let opts = LoadOptions {
        params: defines.into_iter().collect(),
        strict_params: true,
        integrator: integrator.map(|t| (t, params)),
        spp,
        width,
        height,
        seed,
        ..Default::default()
    };
    let path = Path::new(path).to_path_buf();
    let r = py
        .detach(move || {
            let scene = load_file(&path, &opts).map_err(|e| e.to_string())?;
            let integrator = Integrator::from_scene(&scene).map_err(|e| e.to_string())?;
            // The integrator's only pass: a pooled estimator's pixels keep no state
            // beyond their own samples.
            let pass = Pass::only(scene.sampler.sample_count, 0, true);
            let never = std::sync::atomic::AtomicBool::new(false);
            render_pass(&scene, &integrator, &pass, threads, &|_, _| {}, &never)
        })
        .map_err(err)?;
    let (w, h) = (r.image.width, r.image.height);
    let mut aovs = HashMap::new();
    for (name, v) in &r.aovs {
        let a = PyArray1::from_vec(py, v.iter().map(|x| *x as f32).collect())
            .reshape([h, w])?
            .into_any();
        aovs.insert(name.clone(), a);
    }
    Ok((
        image_array(py, &r.image)?,
        image_array(py, &r.variance)?,
        aovs,
    ))
}

/// The registry: (name, summary, unbiased) of every estimator.
#[pyfunction]
fn estimators() -> Vec<(&'static str, &'static str, bool)> {
    ocv_estimators::ESTIMATORS
        .iter()
        .map(|e| (e.name, e.summary, e.unbiased))
        .collect()
}

/// What [`estimate`] returns: estimates (E, 3), coefficients (E, K, 3) or None, intercepts
/// (E, 3) or None, the components of the K coefficients, invalid and null sample counts.
type Estimates<'py> = (
    Bound<'py, PyAny>,
    Option<Bound<'py, PyAny>>,
    Option<Bound<'py, PyAny>>,
    Vec<usize>,
    u64,
    u64,
);

/// Any registered estimator on batches: `f` (E, N, 3), `technique` (E, N), `pdfs`
/// (E, N, M); optionally `control` (E, N, 3) and `control_integral` (E, 3) for `cs`.
#[pyfunction]
#[pyo3(signature = (name, f, technique, pdfs, lam, technique_option, control, control_integral))]
#[allow(clippy::too_many_arguments)]
fn estimate<'py>(
    py: Python<'py>,
    name: &str,
    f: PyReadonlyArray3<'py, f64>,
    technique: PyReadonlyArray2<'py, i64>,
    pdfs: PyReadonlyArray3<'py, f64>,
    lam: f64,
    technique_option: usize,
    control: Option<PyReadonlyArray3<'py, f64>>,
    control_integral: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Estimates<'py>> {
    let info = lookup(name).map_err(err)?;
    if info.adapts {
        return Err(err(format!(
            "{name} adapts the mixture weights from a pixel's earlier samples while it \
             renders; a batch of samples already drawn has fixed weights (use the estimator \
             it wraps, or render with it)"
        )));
    }
    let (fs, ts, ps) = (f.shape(), technique.shape(), pdfs.shape());
    let (e, n, m) = (ps[0], ps[1], ps[2]);
    if fs != [e, n, 3] || ts != [e, n] {
        return Err(err(format!(
            "shapes disagree: f {fs:?} must be (estimates, samples, 3), technique {ts:?} \
             (estimates, samples) and pdfs {ps:?} (estimates, samples, components)"
        )));
    }
    if e == 0 || n == 0 || m == 0 {
        return Err(err("no estimates, samples or components"));
    }
    if info.needs_control != control.is_some() || control.is_some() != control_integral.is_some() {
        return Err(err(if info.needs_control {
            format!("{name} needs control= (E, N, 3) and control_integral= (E, 3)")
        } else {
            format!("{name} takes no control function")
        }));
    }
    let (f, t, p) = (f.as_array(), technique.as_array(), pdfs.as_array());
    let g = control.as_ref().map(|c| c.as_array());
    let gi = control_integral.as_ref().map(|c| c.as_array());
    if let (Some(g), Some(gi)) = (&g, &gi) {
        if g.shape() != [e, n, 3] || gi.shape() != [e, 3] {
            return Err(err(format!(
                "control must be (estimates, samples, 3) and control_integral (estimates, 3); \
                 got {:?} and {:?}",
                g.shape(),
                gi.shape()
            )));
        }
    }
    // The deterministic mixture: every estimate must draw the same number from each
    // component (its counts n_j give the weights α_j = n_j / N).
    let mut counts = vec![0usize; m];
    for k in 0..e {
        let mut c = vec![0usize; m];
        for i in 0..n {
            let j = t[[k, i]];
            if j < 0 || j as usize >= m {
                return Err(err(format!(
                    "technique[{k}, {i}] = {j} is not a component (0 ≤ j < {m})"
                )));
            }
            c[j as usize] += 1;
        }
        if k == 0 {
            counts = c;
        } else if c != counts {
            return Err(err(format!(
                "estimate {k} draws {c:?} samples per component, estimate 0 {counts:?}: a \
                 deterministic mixture draws the same counts in every estimate"
            )));
        }
    }
    let layout = MixtureLayout::from_counts(&counts).map_err(err)?;
    let opts = EstimatorOptions {
        ocv: OcvOptions {
            lambda: lam,
            ..Default::default()
        },
        technique: technique_option,
    };
    let mut est = Estimator::new(info.make(&opts), &layout).map_err(err)?;
    let mut pool = Pool::default();
    if info.pooled {
        est.swap_pool(&mut pool);
    }
    let mut values = Vec::with_capacity(e * 3);
    let mut coefs: Vec<f64> = Vec::new();
    let mut intercepts: Vec<f64> = Vec::new();
    let mut components = Vec::new();
    let mut deferred: Vec<Vec<f64>> = Vec::new();
    let (mut invalid, mut null) = (0u64, 0u64);
    let mut row = vec![0.0; m];
    for k in 0..e {
        if let Some(gi) = &gi {
            est.set_control_integral([gi[[k, 0]], gi[[k, 1]], gi[[k, 2]]]);
        }
        for i in 0..n {
            for (j, r) in row.iter_mut().enumerate() {
                *r = p[[k, i, j]];
            }
            let mut s = Sample::new(
                [f[[k, i, 0]], f[[k, i, 1]], f[[k, i, 2]]],
                t[[k, i]] as usize,
                &row,
            );
            if let Some(g) = &g {
                s = s.with_control([g[[k, i, 0]], g[[k, i, 1]], g[[k, i, 2]]]);
            }
            est.add(&s);
        }
        let r = est
            .finish()
            .map_err(|x| err(format!("estimate {k}: {x}")))?;
        invalid += u64::from(r.invalid);
        null += u64::from(r.null);
        values.extend(r.value);
        if info.deferred {
            deferred.push(est.controls().to_vec());
        }
        if let Some(fit) = est.fit() {
            if k == 0 {
                components = fit.components.to_vec();
            }
            if fit.components.len() == components.len() {
                coefs.extend(fit.coefficients.iter().flatten());
                if let Some(b0) = fit.intercept {
                    intercepts.extend(b0);
                }
            }
        }
    }
    if info.deferred {
        let slopes = est.pool_slopes().to_vec();
        for (k, controls) in deferred.iter().enumerate() {
            let v = apply_slopes(
                [values[3 * k], values[3 * k + 1], values[3 * k + 2]],
                controls,
                &slopes,
            );
            values[3 * k..3 * k + 3].copy_from_slice(&v);
        }
    }
    let values = PyArray1::from_vec(py, values).reshape([e, 3])?.into_any();
    let k = components.len();
    let coefs = (k > 0 && coefs.len() == e * k * 3)
        .then(|| PyArray1::from_vec(py, coefs).reshape([e, k, 3]))
        .transpose()?
        .map(Bound::into_any);
    let intercepts = (intercepts.len() == e * 3)
        .then(|| PyArray1::from_vec(py, intercepts).reshape([e, 3]))
        .transpose()?
        .map(Bound::into_any);
    Ok((values, coefs, intercepts, components, invalid, null))
}

/// Scores renders (K, H, W, 3) of one method against a reference (H, W, 3) with an
/// optional variance (H, W, 3); returns the scores as JSON text.
#[pyfunction]
#[pyo3(signature = (renders, reference, variance, scale, exposure, ppd, label))]
#[allow(clippy::too_many_arguments)]
fn metrics(
    py: Python<'_>,
    renders: PyReadonlyArray4<'_, f64>,
    reference: PyReadonlyArray3<'_, f64>,
    variance: Option<PyReadonlyArray3<'_, f64>>,
    scale: f64,
    exposure: f64,
    ppd: f64,
    label: &str,
) -> PyResult<String> {
    let r = array_image(&reference, "the reference")?;
    let v = variance
        .as_ref()
        .map(|v| array_image(v, "the variance"))
        .transpose()?;
    let images = render_set(&renders, "the images")?;
    let settings = ScoreSettings {
        scale,
        exposure,
        pixels_per_degree: ppd,
    };
    let label = label.to_string();
    let json = py
        .detach(move || {
            let reference = reference_from(r, v)?;
            score(&label, &images, &reference, &settings).map(|s| s.to_json().to_string())
        })
        .map_err(err)?;
    Ok(json)
}

/// LDR-FLIP of test (H, W, 3) against reference: (mean, per-pixel map (H, W)).
#[pyfunction]
fn flip<'py>(
    py: Python<'py>,
    test: PyReadonlyArray3<'py, f64>,
    reference: PyReadonlyArray3<'py, f64>,
    exposure: f64,
    ppd: f64,
) -> PyResult<(f64, Bound<'py, PyAny>)> {
    let t = array_image(&test, "the test image")?;
    let r = array_image(&reference, "the reference")?;
    let f = ocv_eval::flip::flip(&t, &r, exposure, ppd).map_err(err)?;
    let map = PyArray1::from_vec(py, f.map)
        .reshape([r.height, r.width])?
        .into_any();
    Ok((f.mean, map))
}

/// Writes the interactive viewer page `path` of `images` ((label, (K, H, W, 3)) pairs:
/// K independent renders each) against `reference` (with its variance), as a report's
/// `viewer.html`.
#[pyfunction]
#[pyo3(signature = (path, title, reference, variance, images, scale))]
fn viewer(
    py: Python<'_>,
    path: &str,
    title: &str,
    reference: PyReadonlyArray3<'_, f64>,
    variance: Option<PyReadonlyArray3<'_, f64>>,
    images: Vec<(String, PyReadonlyArray4<'_, f64>)>,
    scale: f64,
) -> PyResult<()> {
    let r = array_image(&reference, "the reference")?;
    let v = variance
        .as_ref()
        .map(|v| array_image(v, "the reference variance"))
        .transpose()?;
    let mut sets = Vec::with_capacity(images.len());
    for (label, a) in &images {
        sets.push((label.clone(), render_set(a, label)?));
    }
    let (path, title) = (path.to_string(), title.to_string());
    py.detach(move || {
        let reference = reference_from(r, v)?;
        let mut c = ocv_eval::compare::SceneComparison::of_images(&title, reference, scale);
        for (label, imgs) in &sets {
            c.add_external(label, imgs, 0)?;
        }
        let meta = ocv_eval::report::viewer::ViewerMeta {
            command: "ocv.viewer (Python)".into(),
            version: env!("CARGO_PKG_VERSION").into(),
        };
        let page = ocv_eval::report::viewer::page(&title, std::slice::from_ref(&c), None, &meta)?;
        ocv_render::image::write_atomic(Path::new(&path), page.as_bytes())
    })
    .map_err(err)
}

/// An EXR file's RGB as an (H, W, 3) float32 array.
#[pyfunction]
fn read_exr<'py>(py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyAny>> {
    let img = py
        .detach(|| Image::read_exr(Path::new(path)))
        .map_err(err)?;
    image_array(py, &img)
}

/// The native module.
#[pymodule]
fn _ocv(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(estimators, m)?)?;
    m.add_function(wrap_pyfunction!(estimate, m)?)?;
    m.add_function(wrap_pyfunction!(metrics, m)?)?;
    m.add_function(wrap_pyfunction!(flip, m)?)?;
    m.add_function(wrap_pyfunction!(cluster::cli, m)?)?;
    m.add_function(wrap_pyfunction!(cluster::run_job, m)?)?;
    m.add_function(wrap_pyfunction!(read_exr, m)?)?;
    m.add_function(wrap_pyfunction!(viewer, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

"""ocv from Python: render Mitsuba 3 scenes, run any of ocv's estimators on your own
sample arrays, and score images from any renderer.

    import ocv
    img = ocv.render("scene.xml", estimator="ocv", spe=8, spp=16)      # (H, W, 3) float32
    out = ocv.estimate("ocv", f, technique, pdfs)                      # your own integrand
    s = ocv.metrics(mitsuba_images, reference, reference_variance=var) # perceptual, relMSE, FLIP, bias
    r = ocv.sweep("scene.xml", estimators="mis,ocv", ray=True)         # equal time, on Ray

Everything runs in ocv's Rust crates (the native module ``ocv._ocv``); see docs/python.md.
"""

import json as _json

import numpy as _np

from . import _ocv

__version__ = _ocv.__version__
__all__ = ["render", "estimators", "estimate", "metrics", "flip", "viewer", "sweep",
           "reference", "read_exr", "main", "__version__"]


def _pairs(d):
    out = []
    for k, v in (d or {}).items():
        if isinstance(v, bool):
            v = "true" if v else "false"
        out.append((str(k), str(v)))
    return out


def render(path, integrator=None, estimator=None, spe=None, spp=None, seed=None,
           width=None, height=None, threads=0, params=None, variance=False, aovs=False,
           **defines):
    """Renders the Mitsuba 3 scene file ``path``; returns its image as a float32 array
    (H, W, 3), as ``ocv render`` would write it with the same settings.

    - ``integrator``: replace the scene's integrator (``"direct"``, ``"path"``, ``"dms"``,
      ...) with ``params`` (a dict of its properties, e.g. ``{"max_depth": -1}``);
    - ``estimator`` and ``spe`` select the ``dms`` integrator's estimator (any name of
      :func:`estimators`) and samples per estimate, implying ``integrator="dms"``;
    - ``spp``, ``width``, ``height``, ``seed`` override the sensor's; ``threads=0`` uses
      every core (the image is the same for any number);
    - further keyword arguments are the scene's ``$name`` parameters (``-D name=value``);
    - ``variance=True`` also returns the per-pixel variance of the image (H, W, 3),
      ``aovs=True`` a dict of the integrator's per-pixel outputs (H, W); the result is
      then a tuple ``(image, [variance], [aovs])`` in that order.
    """
    params = _pairs(params)
    if estimator is not None:
        params.append(("estimator", str(estimator)))
    if spe is not None:
        params.append(("spe", str(int(spe))))
    if integrator is None and (estimator is not None or spe is not None):
        integrator = "dms"
    if integrator is None and params:
        raise ValueError("params= needs integrator= (the integrator they belong to)")
    image, var, aov = _ocv.render(str(path), integrator, params, _pairs(defines),
                                  spp, width, height, seed, int(threads))
    out = (image,)
    if variance:
        out += (var,)
    if aovs:
        out += (aov,)
    return out[0] if len(out) == 1 else out


def estimators():
    """Every estimator of the registry: a list of (name, summary, unbiased)."""
    return _ocv.estimators()


def estimate(estimator, f, technique, pdfs, lam=1.0, single_technique=0, control=None,
             control_integral=None):
    """Runs a registered estimator on samples you drew from a deterministic mixture.

    - ``f``: the integrand at each sample, shape (E, N) or (E, N, 3) for E estimates of
      N samples each;
    - ``technique``: the component (0..M-1) that drew each sample, (E, N) or (N,) for the
      same order in every estimate; every estimate must draw the same number of samples
      from each component (their counts n_j give the weights alpha_j = n_j / N);
    - ``pdfs``: the density of *every* component at each sample, (E, N, M);
    - ``lam``: the OCV ridge penalty (the paper's lambda = 1); ``single_technique``: the
      technique of ``single`` and ``cs``; ``control`` (like ``f``) and
      ``control_integral`` (E,) or (E, 3): the correlated function of ``cs``.

    Returns a dict: ``estimates`` (E,) or (E, 3) like ``f``; ``coefficients`` (E, K) or
    (E, K, 3), the fitted coefficients of each estimate for ``components`` (OCV's beta,
    optimal MIS's alpha), or None; ``intercept`` (OCV's b0) or None; ``invalid`` and
    ``null``: samples with non-finite values and failed draws (density zero), counted.
    Pooled estimators (``ocv-carry``, ``ocv-pool``, ``ocv-shrink``, ``ocv-pixel``) treat the
    E estimates, in order, as one pixel's.
    """
    f = _np.asarray(f, dtype=_np.float64)
    scalar = f.ndim == 2
    if scalar:
        f = _np.repeat(f[:, :, None], 3, axis=2)
    if f.ndim != 3 or f.shape[2] != 3:
        raise ValueError(f"f must have shape (E, N) or (E, N, 3), got {f.shape}")
    e, n = f.shape[:2]
    t = _np.asarray(technique)
    if t.ndim == 1:
        t = _np.broadcast_to(t, (e, n))
    t = _np.ascontiguousarray(t, dtype=_np.int64)
    p = _np.ascontiguousarray(pdfs, dtype=_np.float64)
    g = gi = None
    if control is not None:
        g = _np.asarray(control, dtype=_np.float64)
        if g.ndim == 2:
            g = _np.repeat(g[:, :, None], 3, axis=2)
        gi = _np.asarray(control_integral, dtype=_np.float64)
        if gi.ndim == 1:
            gi = _np.repeat(gi[:, None], 3, axis=1)
        g, gi = _np.ascontiguousarray(g), _np.ascontiguousarray(gi)
    values, coefs, b0, components, invalid, null = _ocv.estimate(
        str(estimator), _np.ascontiguousarray(f), t, p, float(lam), int(single_technique), g, gi)
    if scalar:
        values = values[:, 0]
        coefs = None if coefs is None else coefs[:, :, 0]
        b0 = None if b0 is None else b0[:, 0]
    return {"estimates": values, "coefficients": coefs, "intercept": b0,
            "components": list(components), "invalid": invalid, "null": null}


def _image(a, what):
    a = _np.asarray(a, dtype=_np.float64)
    if a.ndim == 3 and a.shape[2] == 4:
        a = a[:, :, :3]
    if a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"{what} must have shape (H, W, 3), got {a.shape}")
    return _np.ascontiguousarray(a)


def metrics(images, reference, reference_variance=None, scale=80.0, exposure=0.0,
            ppd=67.0, label="image"):
    """Scores an image (H, W, 3), or independent renders of one method (K, H, W, 3) or a
    list of them, against ``reference`` (H, W, 3), as ``ocv metrics`` does.

    Returns a dict: ``perceptual`` (Fan et al.'s eq. 12, noise-corrected with
    ``reference_variance``, the per-pixel RGB variance of the reference), ``rel_mse``,
    ``mse``, ``flip`` (NVIDIA's LDR-FLIP of the sRGB display at ``exposure`` stops) of the
    renders' mean image, ``rel_mse_each`` (one render's), and ``bias``: the mean signed
    error of the image and of the worst 4x4 cell with z-scores from the spread between
    renders (``None`` with fewer than 8 renders). RGBA arrays lose their alpha.
    """
    images = _renders(images, label)
    ref = _image(reference, "the reference")
    var = None if reference_variance is None else _image(reference_variance, "the variance")
    text = _ocv.metrics(images, ref, var, float(scale),
                        float(exposure), float(ppd), str(label))
    return _json.loads(text)


def flip(test, reference, exposure=0.0, ppd=67.0):
    """NVIDIA's LDR-FLIP of ``test`` against ``reference`` (both (H, W, 3), linear),
    displayed at ``exposure`` stops: (mean, per-pixel error map (H, W))."""
    return _ocv.flip(_image(test, "the test image"), _image(reference, "the reference"),
                     float(exposure), float(ppd))


def _renders(images, label):
    if isinstance(images, (list, tuple)):
        images = _np.stack([_image(i, f"every image of {label!r}") for i in images])
    images = _np.asarray(images, dtype=_np.float64)
    if images.ndim == 3:
        images = images[None]
    if images.ndim == 4 and images.shape[3] == 4:
        images = images[..., :3]
    if images.ndim != 4 or images.shape[3] != 3:
        raise ValueError(f"{label!r}: images must have shape (H, W, 3) or (K, H, W, 3), "
                         f"got {images.shape}")
    return _np.ascontiguousarray(images)


def viewer(path, reference, images, reference_variance=None, title="ocv viewer",
           scale=80.0):
    """Writes ``path``, the interactive HDR viewer page of a report (one self-contained
    HTML file: open it from disk), for ``images`` against ``reference`` (H, W, 3).

    ``images`` is a dict ``{label: image}``, an image being one (H, W, 3) array or K
    independent renders ((K, H, W, 3) or a list; the page shows their mean and its table
    their errors and measured bias, as :func:`metrics`). In the page, keys 1-9 flip
    between the reference and the images in order, the wheel zooms (pixel-exact, with a
    value readout), ``e``/``E`` change the exposure, ``c`` false colour, ``x`` the
    relative-error map.
    """
    ref = _image(reference, "the reference")
    var = None if reference_variance is None else _image(reference_variance, "the variance")
    pairs = [(str(label), _renders(imgs, label)) for label, imgs in images.items()]
    _ocv.viewer(str(path), str(title), ref, var, pairs, float(scale))
    return str(path)


def read_exr(path):
    """An EXR file's RGB as a float32 array (H, W, 3)."""
    return _ocv.read_exr(str(path))


def main(argv=None):
    """Runs the ``ocv`` command line ``argv`` (default ``sys.argv[1:]``), as the ``ocv``
    binary would, with ``--ray ADDRESS`` rendering the passes on a Ray cluster. Returns
    the exit status (errors are printed as the binary prints them)."""
    import sys

    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    try:
        _cli(argv)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return 0


def _cli(argv):
    from . import _ray

    _ocv.cli(list(argv), _ray.connect)


def _ray_flags(ray, ray_threads):
    if ray is False or ray is None:
        return []
    address = "local" if ray is True else str(ray)
    return ["--ray", address, "--ray-threads", str(int(ray_threads))]


def _scene_flags(spe, width, height, seed, defines):
    out = []
    for k, v in _pairs(defines):
        out += ["-D", f"{k}={v}"]
    for name, v in (("spe", spe), ("width", width), ("height", height), ("seed", seed)):
        if v is not None:
            out += [f"--{name}", str(int(v))]
    return out


def _ref_flags(ref_spp, ref_passes, cache):
    out = []
    if ref_spp is not None:
        out += ["--ref-spp", str(int(ref_spp))]
    if ref_passes is not None:
        out += ["--ref-passes", str(int(ref_passes))]
    if cache is not None:
        out += ["--cache", str(cache)]
    return out


def sweep(path, estimators=None, spes=None, budget=4.0, out=None, ref_spp=None,
          ref_passes=None, cache=None, replay=None, ray=False, ray_threads=1, threads=0,
          spe=None, width=None, height=None, seed=None, quiet=True, **defines):
    """``ocv sweep``: every estimator (a list or ``"mis,ocv"``; default all) at every
    samples-per-estimate of ``spes`` and plain ``direct`` at ``budget`` seconds each, on
    the scene file ``path``, written as a report to ``out``. Returns its
    ``results.json`` as a dict, with ``"out"`` (the folder) and ``"plan"`` (the path of
    its ``plan.json``, which ``replay=`` renders again exactly).

    ``ray=True`` renders the passes on a Ray cluster (the one ``ray.init()`` finds or
    starts), ``ray="host:port"`` on that one, each task with ``ray_threads`` threads; the
    numbers are those of a local run of the same passes. Keyword arguments are the
    scene's ``$name`` parameters.
    """
    import os

    if out is None:
        out = "sweep-" + os.path.splitext(os.path.basename(str(path)))[0]
    argv = ["sweep", str(path), "--budget", repr(float(budget)), "--out", str(out),
            "--threads", str(int(threads))]
    if estimators is not None:
        argv += ["--estimators", estimators if isinstance(estimators, str)
                 else ",".join(estimators)]
    if spes is not None:
        argv += ["--spes", spes if isinstance(spes, str) else ",".join(str(int(s)) for s in spes)]
    if replay is not None:
        argv += ["--replay", str(replay)]
    if quiet:
        argv.append("--quiet")
    argv += _ref_flags(ref_spp, ref_passes, cache)
    argv += _scene_flags(spe, width, height, seed, defines) + _ray_flags(ray, ray_threads)
    _cli(argv)
    with open(os.path.join(str(out), "results.json")) as f:
        results = _json.load(f)
    results["out"] = str(out)
    results["plan"] = os.path.join(str(out), "plan.json")
    return results


def reference(path, output, ref_spp=None, ref_passes=None, cache=None, ray=False,
              ray_threads=1, threads=0, spe=None, width=None, height=None, seed=None,
              quiet=True, **defines):
    """``ocv reference``: the scene's cached high-sample balance-MIS reference (rendered,
    resumed or found in the cache), written to ``output`` (an ``.exr``, with
    ``*_variance.exr`` beside it). Returns ``(image, variance)`` as (H, W, 3) arrays.
    ``ray`` and ``ray_threads`` as in :func:`sweep`: the reference is the same, bit for
    bit, as one rendered here."""
    argv = ["reference", str(path), "--output", str(output), "--threads", str(int(threads))]
    if quiet:
        argv.append("--quiet")
    argv += _ref_flags(ref_spp, ref_passes, cache)
    argv += _scene_flags(spe, width, height, seed, defines) + _ray_flags(ray, ray_threads)
    _cli(argv)
    out = str(output)
    return read_exr(out), read_exr(out[: -len(".exr")] + "_variance.exr")

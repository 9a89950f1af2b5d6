"""Tests of the ocv Python package: rendering agrees with `ocv render`, the estimators are
unbiased (or consistent) on an integral with a known answer, and a Mitsuba 3 render
(`mi.render`) scored by ocv against an ocv reference shows no bias. Run with
`python -m pytest python/tests` in a venv where `pip install ./python` was run (CI: the
Mitsuba venv `.venv-peer`)."""

import os
import subprocess
import sys
import tempfile

import numpy as np
import pytest

import ocv

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CBOX = os.path.join(REPO, "scenes", "builtin", "cbox.xml")
LIGHTS = os.path.join(REPO, "scenes", "crosscheck", "lights.xml")


def ocv_binary():
    exe = os.environ.get("OCV_BIN", os.path.join(REPO, "target", "release", "ocv"))
    if not os.path.exists(exe):
        pytest.skip(f"no ocv binary at {exe} (cargo build --release, or set OCV_BIN)")
    return exe


def read_exr(path):
    mi = pytest.importorskip("mitsuba")
    mi.set_variant("scalar_rgb")
    return np.array(mi.Bitmap(path), dtype=np.float32)[:, :, :3]


def test_render_equals_the_command_line():
    img = ocv.render(CBOX, estimator="ocv", spe=8, spp=4, width=24, height=20, seed=3)
    assert img.shape == (20, 24, 3) and img.dtype == np.float32
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "o.exr")
        subprocess.run([ocv_binary(), "render", CBOX, "--estimator", "ocv", "--spe", "8",
                        "--spp", "4", "--width", "24", "--height", "20", "--seed", "3",
                        "-o", out, "-q"], check=True, capture_output=True)
        assert np.array_equal(read_exr(out), img)
    # Another seed gives another image; the same seed the same one.
    assert not np.array_equal(img, ocv.render(CBOX, estimator="ocv", spe=8, spp=4,
                                              width=24, height=20, seed=4))
    again = ocv.render(CBOX, estimator="ocv", spe=8, spp=4, width=24, height=20, seed=3,
                       threads=1)
    assert np.array_equal(img, again)


def test_render_returns_variance_and_aovs_and_refuses_bad_input():
    img, var, aovs = ocv.render(CBOX, estimator="ocv", spe=8, spp=4, width=16, height=16,
                                variance=True, aovs=True)
    assert var.shape == img.shape and (var >= 0).all() and var.max() > 0
    assert aovs and all(a.shape == (16, 16) for a in aovs.values())
    with pytest.raises(ValueError, match="estimator"):
        ocv.render(CBOX, estimator="no-such-estimator")
    with pytest.raises(ValueError, match="does not exist|cannot"):
        ocv.render(os.path.join(REPO, "no-such-scene.xml"))
    with pytest.raises(ValueError, match="not used"):
        ocv.render(CBOX, spp=1, width=4, height=4, typo=1)


def integral_samples(estimates, n, rng):
    """Samples of int_0^1 (x^2 + 0.1) dx from a uniform and a linear (2x) component, half
    each, for `estimates` estimates of `n` samples."""
    half = n // 2
    u = rng.random((estimates, n))
    t = np.concatenate([np.zeros(half, int), np.ones(n - half, int)])
    x = np.where(t[None, :] == 0, u, np.sqrt(u))
    pdfs = np.stack([np.ones_like(x), 2 * x], axis=2)
    return x * x + 0.1, t, pdfs


UNBIASED = {name for name, _, unbiased in ocv.estimators() if unbiased}


@pytest.mark.parametrize("name", ["single", "mis", "power", "ocv-unbiased", "ocv-carry",
                                  "ocv", "ocv-pool", "ocv-shrink", "ocv-pixel", "omis"])
def test_estimators_on_a_known_integral(name):
    truth = 1 / 3 + 0.1
    rng = np.random.default_rng(1)
    f, t, pdfs = integral_samples(4000, 16, rng)
    out = ocv.estimate(name, f, t, pdfs)
    est = out["estimates"]
    assert est.shape == (4000,)
    se = est.std(ddof=1) / np.sqrt(len(est))
    if name in UNBIASED:
        assert abs(est.mean() - truth) < 4 * se, (est.mean(), se)
    else:
        # Biased but consistent: with 8 times the samples per estimate the bias falls
        # (O(1/N): by 8; allowed: by 4, plus the noise). Without the ridge penalty
        # (lam=0), whose shrinkage offsets part of the bias at small N (measured on this
        # integral, 20000 estimates: -4e-5 at N = 16 with lam = 1 but -6.4e-3 with
        # lam = 0; -3.1e-4 and -3.5e-4 at N = 256).
        f, t, pdfs = integral_samples(20000, 16, rng)
        f2, t2, p2 = integral_samples(20000, 128, rng)
        est = ocv.estimate(name, f, t, pdfs, lam=0.0)["estimates"]
        est2 = ocv.estimate(name, f2, t2, p2, lam=0.0)["estimates"]
        se = est.std(ddof=1) / np.sqrt(len(est))
        se2 = est2.std(ddof=1) / np.sqrt(len(est2))
        bias16 = abs(est.mean() - truth)
        assert abs(est2.mean() - truth) < 4 * se2 + bias16 / 4, (est.mean(), est2.mean())
        if name in ("ocv", "omis"):
            # Their bias at N = 16 is plain to see: the test has the power to fail.
            assert bias16 > 8 * se, (est.mean(), se)
    if name.startswith("ocv"):
        assert out["coefficients"].shape == (4000, 1)
        assert out["components"] == [0]
        # A linear combination of the two densities explains most of this integrand:
        # every OCV variant has a lower variance than MIS.
        mis = ocv.estimate("mis", f, t, pdfs)["estimates"]
        assert est.var() < mis.var()


def test_estimate_rgb_shapes_and_errors():
    rng = np.random.default_rng(2)
    f, t, pdfs = integral_samples(10, 8, rng)
    rgb = np.stack([f, 2 * f, 3 * f], axis=2)
    out = ocv.estimate("mis", rgb, t, pdfs)
    assert out["estimates"].shape == (10, 3)
    assert np.allclose(out["estimates"][:, 1], 2 * out["estimates"][:, 0])
    with pytest.raises(ValueError, match="same counts"):
        t2 = np.tile(t, (10, 1))
        t2[3] = 0
        ocv.estimate("mis", f, t2, pdfs)
    with pytest.raises(ValueError, match="not a component"):
        ocv.estimate("mis", f, t + 1, pdfs)
    with pytest.raises(ValueError, match="adapts"):
        ocv.estimate("mis-adapt", f, t, pdfs)
    with pytest.raises(ValueError, match="shapes disagree"):
        ocv.estimate("mis", f, t, pdfs[:, :4])
    with pytest.raises(ValueError):
        ocv.estimate("no-such", f, t, pdfs)
    names = [e[0] for e in ocv.estimators()]
    assert "ocv" in names and "mis" in names


def mitsuba_renders(scene, seeds, spp, size):
    """`mi.render` of `scene` with Mitsuba 3's own `direct`, one image per seed."""
    mi = pytest.importorskip("mitsuba")
    mi.set_variant("scalar_rgb")
    sys.path.insert(0, os.path.join(REPO, "tools"))
    from mitsuba_render import prepared_scene
    tmp = prepared_scene(scene, integrator="direct", spp=spp, width=size, height=size)
    mi.file_resolver().append(os.path.dirname(scene))
    try:
        s = mi.load_file(tmp)
    finally:
        os.unlink(tmp)
    return [np.array(mi.render(s, seed=k), dtype=np.float64)[:, :, :3] for k in seeds]


def test_a_mitsuba_render_scored_against_an_ocv_reference():
    size = 32
    ref, var = ocv.render(LIGHTS, integrator="direct", spp=2048, width=size, height=size,
                          seed=1000, variance=True)
    theirs = mitsuba_renders(LIGHTS, range(8), 32, size)
    ours = [ocv.render(LIGHTS, integrator="direct", spp=32, width=size, height=size, seed=k)
            for k in range(8)]
    m = ocv.metrics(theirs, ref, reference_variance=var, label="mitsuba")
    o = ocv.metrics(ours, ref, reference_variance=var, label="ocv")
    assert m["renders"] == 8 and m["label"] == "mitsuba"
    # Both renderers agree with the reference: no bias beyond noise over the image and
    # in every 4x4 cell (the worst of 16 cells is allowed 4.5 sigma).
    for s in (m, o):
        assert abs(s["bias"]["z"]) < 4, s
        assert abs(s["bias"]["worst_cell_z"]) < 4.5, s
        assert s["flip"] < 0.2
    # Same algorithm, same spp: the errors are alike.
    assert 0.5 < m["rel_mse"] / o["rel_mse"] < 2, (m, o)
    # A 20% brighter image is seen as biased.
    off = ocv.metrics([1.2 * t for t in theirs], ref, reference_variance=var)
    assert off["bias"]["z"] > 6 and abs(off["bias"]["relative"] - 0.2) < 0.02, off


def test_flip_agrees_with_nvidias_package():
    fe = pytest.importorskip("flip_evaluator")
    rng = np.random.default_rng(3)
    ref = rng.random((40, 50, 3)) * np.linspace(0.2, 1.0, 50)[None, :, None]
    test = np.clip(ref + 0.1 * rng.standard_normal(ref.shape), 0, None)
    mean, fmap = ocv.flip(test, ref)
    assert fmap.shape == (40, 50)

    def disp(a):
        a = np.clip(a, 0, 1)
        s = np.where(a <= 0.0031308, 12.92 * a, 1.055 * a ** (1 / 2.4) - 0.055)
        return (np.round(s * 255) / 255).astype(np.float32)

    _, theirs, _ = fe.evaluate(disp(ref), disp(test), "LDR", applyMagma=False)
    assert abs(mean / theirs - 1) < 5e-3, (mean, theirs)
    assert ocv.metrics(test, ref)["flip"] == pytest.approx(mean, rel=1e-12)

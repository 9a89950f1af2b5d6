"""Sweeps and references on Ray give the numbers of a local run: a local Ray cluster with
two workers (``ray start --head --num-cpus 2``) renders a reference, bit for bit the one
rendered here, through ``ocv.reference(..., ray=ADDRESS)`` and through the ``ocv``
binary's ``--ray ADDRESS``; and an equal-time sweep on it (with a pooled estimator, whose
passes depend on each other) replays here from its ``plan.json`` to identical errors and
bias. Needs Ray (``pip install ray``) beside the ``ocv`` package."""

import json
import os
import secrets
import socket
import subprocess
import sys
import tempfile

import numpy as np
import pytest

import ocv

ray = pytest.importorskip("ray") if os.environ.get("OCV_RAY_OPTIONAL") else __import__("ray")

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CBOX = os.path.join(REPO, "scenes", "builtin", "cbox.xml")
CHECKERS = os.path.join(REPO, "scenes", "builtin", "checkers.xml")
RAY = os.path.join(os.path.dirname(sys.executable), "ray")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster():
    port = free_port()
    # Ray's token authentication: one token for this cluster, its drivers and workers.
    os.environ.setdefault("RAY_AUTH_TOKEN", secrets.token_hex(32))
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
    subprocess.run([RAY, "start", "--head", f"--port={port}", "--num-cpus=2",
                    "--include-dashboard=false", "--disable-usage-stats"],
                   check=True, capture_output=True, env=env)
    address = f"127.0.0.1:{port}"
    try:
        yield address
    finally:
        if ray.is_initialized():
            ray.shutdown()
        subprocess.run([RAY, "stop", "--force"], capture_output=True, env=env)


def test_a_reference_on_ray_is_the_local_one(cluster):
    with tempfile.TemporaryDirectory() as d:
        size = dict(width=24, height=20, ref_spp=8, ref_passes=4)
        here, var_here = ocv.reference(CBOX, os.path.join(d, "a.exr"),
                                       cache=os.path.join(d, "c1"), **size)
        there, var_there = ocv.reference(CBOX, os.path.join(d, "b.exr"),
                                         cache=os.path.join(d, "c2"), ray=cluster, **size)
        assert ray.cluster_resources().get("CPU") == 2
        assert here.shape == (20, 24, 3) and here.max() > 0
        assert np.array_equal(here, there) and np.array_equal(var_here, var_there)
        # The binary hands --ray to `python -m ocv` ($OCV_PYTHON).
        exe = os.environ.get("OCV_BIN", os.path.join(REPO, "target", "release", "ocv"))
        if not os.path.exists(exe):
            pytest.skip(f"no ocv binary at {exe}")
        out = os.path.join(d, "bin.exr")
        subprocess.run([exe, "reference", CBOX, "--width", "24", "--height", "20",
                        "--ref-spp", "8", "--ref-passes", "4", "--cache",
                        os.path.join(d, "c3"), "-o", out, "-q", "--ray", cluster],
                       check=True, capture_output=True,
                       env=dict(os.environ, OCV_PYTHON=sys.executable))
        assert np.array_equal(ocv.read_exr(out), here)


def rows(results):
    keys = ["method", "spp", "perceptual_error", "rel_mse", "mse", "bias_image",
            "bias_image_z", "bias_worst_cell", "bias_worst_cell_z", "bias_passes"]
    return [{k: r[k] for k in keys} for r in results["scenes"][0]["rows"]]


def test_a_sweep_on_ray_replays_here_to_the_same_numbers(cluster):
    with tempfile.TemporaryDirectory() as d:
        common = dict(estimators="mis,ocv-carry", spes=[2, 8], budget=0.3, ref_spp=32,
                      ref_passes=2, cache=os.path.join(d, "cache"), width=24, height=24)
        there = ocv.sweep(CHECKERS, out=os.path.join(d, "ray"), ray=cluster, **common)
        with open(there["plan"]) as f:
            plan = json.load(f)
        assert len(plan["methods"]) == 5
        assert all(len(p) >= 3 for _, p in plan["methods"])  # probes + a set each
        here = ocv.sweep(CHECKERS, out=os.path.join(d, "here"), replay=there["plan"],
                         threads=1, **common)
        assert rows(here) == rows(there)
        assert all(r["rel_mse"] > 0 for r in rows(here))
        # A plan of other configurations is refused, naming what it lacks.
        with pytest.raises(ValueError, match="spe=8"):
            ocv.sweep(CHECKERS, out=os.path.join(d, "bad"), replay=there["plan"],
                      **dict(common, spes=[2]))

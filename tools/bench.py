#!/usr/bin/env python3
"""The speed benchmark: the same Mitsuba 3 XML files rendered by `ocv` and by Mitsuba 3
(`scalar_rgb` and `llvm_ad_rgb`) at equal samples per pixel, at 1 thread and at 2, each
image scored against one high-sample reference so that speed is never bought with a wrong
image. Results go to docs/benchmarks.md (and BENCH_DIR/bench.json).

    .venv-peer/bin/python tools/bench.py                  # everything (about 20-30 min here)
    .venv-peer/bin/python tools/bench.py --scenes cbox --repeats 1
    .venv-peer/bin/python tools/bench.py --smoke          # tiny images, checks the program (CI)
    .venv-peer/bin/python tools/bench.py --part overhead  # OCV over MIS in instructions (valgrind)

How each number is taken:
- `ocv`: `target/release/ocv render` (built first, unless --no-build) as a subprocess; its own
  report gives the load time (parse, meshes, BVH) and the render time (tiles only).
- Mitsuba: one long-lived worker process per variant (`--worker VARIANT`), so each scene is
  loaded once (timed: `load`) and rendered once to warm up (timed: `first`, which for
  `llvm_ad_rgb` includes tracing and compiling the kernels, or reading them from Dr.Jit's
  kernel cache); `render` is then the time of one `mi.render` plus evaluation, tracing
  included, as a user calling it again would see.
- Each repeat renders the candidates in turn (ocv, scalar_rgb, llvm_ad_rgb), so slow drift of
  the shared machine hits all of them alike; the table gives each one's median over repeats
  and the ratio of medians.
- OCV's overhead over balance MIS at equal samples (`--part overhead`, in every full run):
  instructions counted by callgrind, each estimator's render share (2k spp less k spp), at
  SPE 1, 4, 16 and 64; time cannot resolve a few percent on a shared machine.
- Error: relMSE (mean over pixels and channels of (x − r)² / (r² + 0.01), as `ocv`'s
  metrics) of each renderer's image against a reference rendered by `ocv` at `--ref-factor`
  times the samples (cached in BENCH_DIR/ref). Mitsuba and ocv render the same estimator, so
  their errors should match; a mismatch is a correctness problem, not a speed result.
"""
import argparse
import datetime
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
SHARED = os.path.join(os.path.dirname(REPO), "shared", "data")
VARIANTS = ["scalar_rgb", "llvm_ad_rgb"]


def scenes(bench_dir, smoke):
    """(name, file, defines, integrator, params, spp, width, height, note) of every
    benchmark scene; a scene whose files are missing is skipped with a message."""
    cbox = os.path.join(SHARED, "scenes", "cornell-box", "scene.xml")
    bunny = os.path.join(SHARED, "meshes", "bunny.ply")
    builtin = os.path.join(REPO, "scenes", "builtin")
    out = [
        ("cbox", cbox, {}, "direct", [], 64, 256, 256, "shared Cornell box (Tungsten's, 32 triangles)"),
        ("bunny", os.path.join(builtin, "buddha.xml"), {"statue": bunny}, "direct", [], 16, 256, 512,
         "the buddha scene with the Stanford bunny (69k triangles), roughplastic"),
        # At 384×256 (16× the scene's default pixels): at 96×64 a render took 0.04–0.1 s, too
        # short for a ratio on a shared machine.
        ("veach-plates", os.path.join(builtin, "veach-plates.xml"), {}, "direct", [], 16, 384, 256,
         "glossy plates, three sphere lights and a small one"),
        ("checkers", os.path.join(builtin, "checkers.xml"), {}, "direct", [], 16, None, None,
         "textured floor, glossy objects"),
        ("bunny-1m", os.path.join(builtin, "buddha.xml"), {"statue": os.path.join(bench_dir, "bunny-1m.ply")},
         "direct", [], 16, 256, 512, "the bunny subdivided to 1.1M triangles"),
        ("cbox-path", cbox, {}, "path", ["max_depth=8"], 64, 256, 256, "shared Cornell box, path tracing, max_depth 8"),
    ]
    if smoke:
        out = [(n, f, d, i, p, 2, 32, 32 if h is None or h == w else 64, note)
               for (n, f, d, i, p, _, w, h, note) in out if n in ("cbox", "bunny", "cbox-path")]
    return out


def subdivided_bunny(src, dst, levels=2):
    """Writes `src` (a PLY) with every triangle split into four, `levels` times, as a binary
    PLY without normals (Mitsuba and ocv both make smooth vertex normals)."""
    import numpy as np
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    mesh = mi.load_dict({"type": "ply", "filename": src})
    p = np.array(mesh.vertex_positions_buffer(), dtype=np.float32).reshape(-1, 3)
    f = np.array(mesh.faces_buffer(), dtype=np.int64).reshape(-1, 3)
    for _ in range(levels):
        edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
        edges.sort(axis=1)
        uniq, inv = np.unique(edges, axis=0, return_inverse=True)
        inv = inv.reshape(-1)
        mids = 0.5 * (p[uniq[:, 0]] + p[uniq[:, 1]])
        m = inv.reshape(3, -1).T + len(p)  # midpoints of edges 01, 12, 20
        p = np.concatenate([p, mids.astype(np.float32)])
        a, b, c = f[:, 0], f[:, 1], f[:, 2]
        m01, m12, m20 = m[:, 0], m[:, 1], m[:, 2]
        f = np.concatenate([np.stack(t, axis=1) for t in
                            ((a, m01, m20), (m01, b, m12), (m20, m12, c), (m01, m12, m20))])
    header = (f"ply\nformat binary_little_endian 1.0\ncomment {os.path.basename(src)} subdivided "
              f"{levels} times by tools/bench.py\nelement vertex {len(p)}\nproperty float x\n"
              f"property float y\nproperty float z\nelement face {len(f)}\n"
              "property list uchar int vertex_indices\nend_header\n")
    faces = np.zeros(len(f), dtype=[("n", "u1"), ("i", "<i4", 3)])
    faces["n"] = 3
    faces["i"] = f
    tmp = dst + ".tmp"
    with open(tmp, "wb") as out:
        out.write(header.encode())
        out.write(p.astype("<f4").tobytes())
        out.write(faces.tobytes())
    os.replace(tmp, dst)
    return len(f)


# ---------------------------------------------------------------- Mitsuba worker

def worker(variant):
    """Reads one JSON request per line on stdin, answers one JSON line on stdout."""
    # Replies go to the original stdout alone; Mitsuba's log (which it prints to stdout)
    # goes to stderr.
    replies = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    sys.path.insert(0, HERE)
    import mitsuba as mi
    import drjit as dr
    from mitsuba_render import prepared_scene
    mi.set_variant(variant)
    loaded, warm = {}, set()
    for line in sys.stdin:
        req = json.loads(line)
        dr.set_thread_count(req["threads"])
        key = json.dumps([req["file"], req["defines"], req["integrator"], req["params"], req["spp"],
                          req["width"], req["height"]])
        reply = {}
        if key not in loaded:
            t = time.perf_counter()
            tmp = prepared_scene(req["file"], integrator=req["integrator"], params=req["params"],
                                 spp=req["spp"], width=req["width"], height=req["height"])
            mi.file_resolver().append(os.path.dirname(os.path.abspath(req["file"])))
            try:
                sc = mi.load_file(tmp, **req["defines"])
            finally:
                os.unlink(tmp)
            reply["load"] = time.perf_counter() - t
            loaded[key] = sc
        sc = loaded[key]
        if (key, req["threads"]) not in warm:
            # The first render at a thread count traces and compiles (llvm_ad_rgb), or
            # reads the kernels from Dr.Jit's cache: timed apart.
            t = time.perf_counter()
            img = mi.render(sc, seed=1000)
            dr.eval(img)
            dr.sync_thread()
            reply["first"] = time.perf_counter() - t
            warm.add((key, req["threads"]))
        t = time.perf_counter()
        img = mi.render(sc, seed=req["seed"])
        dr.eval(img)
        dr.sync_thread()
        reply["render"] = time.perf_counter() - t
        if req.get("output"):
            # Writing with a one-thread pool deadlocks in Mitsuba 3.9 (llvm_ad_rgb).
            dr.set_thread_count(os.cpu_count())
            mi.Bitmap(img).write(req["output"])
        print(json.dumps(reply), file=replies, flush=True)


class Worker:
    def __init__(self, variant):
        self.variant = variant
        self.proc = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--worker", variant],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def render(self, **req):
        self.proc.stdin.write(json.dumps(req) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"the Mitsuba {self.variant} worker died (see its messages above)")
        return json.loads(line)

    def close(self):
        self.proc.stdin.close()
        self.proc.wait()


# ---------------------------------------------------------------- ocv

def render_cmd(ocv, scene, defines, integrator, params, spp, width, height, threads, seed, output, extra=()):
    """The `ocv render` command line of one benchmark render."""
    cmd = [ocv, "render", scene, "--integrator", integrator, "--spp", str(spp), "--threads", str(threads),
           "--seed", str(seed), "-o", output]
    for k, v in defines.items():
        cmd += ["-D", f"{k}={v}"]
    for p in params:
        cmd += ["--param", p]
    if width:
        cmd += ["--width", str(width)]
    if height:
        cmd += ["--height", str(height)]
    return cmd + list(extra)


def ocv_render(ocv, scene, defines, integrator, params, spp, width, height, threads, seed, output, extra=()):
    cmd = render_cmd(ocv, scene, defines, integrator, params, spp, width, height, threads, seed, output, extra)
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{err}")
    load = re.search(r"loaded .* in ([0-9.]+)s \(BVH ([0-9.]+)s(?:, resident ([0-9.]+) MiB)?\):", err)
    render = re.search(r"; render ([0-9.]+)s,", err)
    # ocv's own peak (VmHWM): a child's ru_maxrss starts from this process's size at fork.
    peak = re.search(r"peak memory ([0-9.]+) MiB", err)
    if not (load and render):
        raise RuntimeError(f"could not read the times from ocv's output:\n{err}")
    return {"load": float(load.group(1)), "bvh": float(load.group(2)), "render": float(render.group(1)),
            "peak_rss": float(peak.group(1)) * 2**20 if peak else usage.ru_maxrss * 1024,
            "loaded_rss": float(load.group(3)) * 2**20 if load.group(3) else float("nan")}


def settings_hash(file, defines, integ, params):
    """A short hash of what a reference depends on besides its spp and size: the scene's
    bytes, the files its defines name, the integrator and its parameters (a changed scene
    gets a new reference; `ocv`'s own changes do not, since its references converge)."""
    import hashlib
    h = hashlib.sha256()
    for path in [file] + [v for v in defines.values() if os.path.isfile(v)]:
        with open(path, "rb") as f:
            h.update(f.read())
    h.update(json.dumps([defines, integ, params], sort_keys=True).encode())
    return h.hexdigest()[:12]


def rel_mse(test, ref):
    import numpy as np
    import mitsuba as mi
    if not mi.variant():
        mi.set_variant("scalar_rgb")
    x = np.array(mi.Bitmap(test), dtype=np.float64)[..., :3]
    r = np.array(mi.Bitmap(ref), dtype=np.float64)[..., :3]
    if x.shape != r.shape:
        raise RuntimeError(f"{test} is {x.shape}, its reference {r.shape}")
    return float(np.mean((x - r) ** 2 / (r * r + 0.01)))


# ---------------------------------------------------------------- scaling (ocv alone)

def torus_ply(path, n):
    """A torus of about `n` triangles (an a × b grid of quads), as a binary PLY."""
    import numpy as np
    a = max(3, int(round((n / 6) ** 0.5)))
    b = max(3, n // (2 * a))
    i, j = np.meshgrid(np.arange(a), np.arange(b), indexing="ij")
    u, v = 2 * np.pi * i / a, 2 * np.pi * j / b
    big, small = 1.0, 0.35
    x = (big + small * np.cos(u)) * np.cos(v)
    z = (big + small * np.cos(u)) * np.sin(v)
    y = small * np.sin(u) + small
    p = np.stack([x, y, z], axis=-1).reshape(-1, 3).astype("<f4")
    idx = lambda ii, jj: (ii % a) * b + (jj % b)
    q00, q10, q01, q11 = idx(i, j), idx(i + 1, j), idx(i, j + 1), idx(i + 1, j + 1)
    f = np.concatenate([np.stack([q00, q10, q11], -1).reshape(-1, 3), np.stack([q00, q11, q01], -1).reshape(-1, 3)])
    faces = np.zeros(len(f), dtype=[("n", "u1"), ("i", "<i4", 3)])
    faces["n"], faces["i"] = 3, f
    header = (f"ply\nformat binary_little_endian 1.0\ncomment torus, tools/bench.py\nelement vertex {len(p)}\n"
              "property float x\nproperty float y\nproperty float z\n"
              f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n")
    with open(path + ".tmp", "wb") as out:
        out.write(header.encode())
        out.write(p.tobytes())
        out.write(faces.tobytes())
    os.replace(path + ".tmp", path)
    return len(f)


def scaling_scene(path, mesh=None, lights=1, light_shape="sphere"):
    """A floor, an object (the PLY `mesh`, else a sphere) and `lights` small lights on a
    circle above, of equal total power: spheres of radius 0.1, or (`light_shape`
    "rectangle") squares of side 0.2 facing down."""
    obj = (f'<shape type="ply"><string name="filename" value="{mesh}"/>'
           '<bsdf type="roughplastic"><float name="alpha" value="0.2"/></bsdf></shape>' if mesh else
           '<shape type="sphere"><point name="center" x="0" y="0.7" z="0"/><float name="radius" value="0.7"/>'
           '<bsdf type="roughplastic"><float name="alpha" value="0.2"/></bsdf></shape>')
    import math
    ls = []
    for k in range(lights):
        ang = 2 * math.pi * k / lights
        x, z = 2 * math.cos(ang), 2 * math.sin(ang)
        if light_shape == "rectangle":
            # The same power as a sphere's: 4π·0.1² of area against 0.2², emitting down.
            ls.append(f'<shape type="rectangle"><transform name="to_world"><scale value="0.1"/>'
                      f'<rotate x="1" angle="90"/><translate x="{x:.4f}" y="2.5" z="{z:.4f}"/></transform>'
                      f'<emitter type="area"><rgb name="radiance" value="{60.0 * math.pi / lights:.4f}"/>'
                      '</emitter></shape>')
        else:
            ls.append(f'<shape type="sphere"><point name="center" x="{x:.4f}" y="2.5" '
                      f'z="{z:.4f}"/><float name="radius" value="0.1"/>'
                      f'<emitter type="area"><rgb name="radiance" value="{60.0 / lights:.4f}"/></emitter></shape>')
    xml = f"""<scene version="3.0.0">
    <integrator type="direct"/>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world"><lookat origin="0, 3, 6" target="0, 0.4, 0" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="4"/></sampler>
        <film type="hdrfilm"><integer name="width" value="128"/><integer name="height" value="128"/><rfilter type="box"/></film>
    </sensor>
    <shape type="rectangle">
        <transform name="to_world"><rotate x="1" angle="-90"/><scale value="5"/></transform>
        <bsdf type="diffuse"/>
    </shape>
    {obj}
    {"".join(ls)}
</scene>
"""
    with open(path, "w") as f:
        f.write(xml)
    return path


def scaling(args, ocv, backends):
    """Series of (x, measurements) for time against pixels, SPE, lights and triangles."""
    out, d = {}, os.path.join(args.out, "scaling")
    os.makedirs(d, exist_ok=True)
    img = os.path.join(d, "img.exr")
    cbox = os.path.join(SHARED, "scenes", "cornell-box", "scene.xml")
    reps = args.scaling_repeats

    def timed(scene, integ, params, spp, w, h, extra=(), binary=ocv):
        runs = [ocv_render(binary, scene, {}, integ, params, spp, w, h, 1, r, img, extra) for r in range(reps)]
        return {k: statistics.median(r[k] for r in runs) for k in runs[0]}

    series = set(args.series.split(","))
    sizes = [32, 64, 128] if args.smoke else [64, 128, 256, 512]
    out["pixels"] = []
    for n in sizes if "pixels" in series else []:
        r = timed(cbox, "direct", [], 16, n, n)
        out["pixels"].append({"x": n * n, **r})
        print(f"scaling: pixels {n}² {r['render']:.3f}s", file=sys.stderr)
    # ocv-carry is dms's default estimator (unbiased at any SPE).
    out["spe"] = {"mis": [], "ocv": [], "ocv-carry": []}
    for spe in ([1, 4] if args.smoke else [1, 4, 16, 64]) if "spe" in series else []:
        # The two estimators take turns in every repeat, so that the shared machine's drift
        # hits both alike (their ratio is OCV's overhead).
        runs = {est: [] for est in out["spe"]}
        for r in range(reps):
            for est in runs:
                runs[est].append(ocv_render(ocv, cbox, {}, "dms", [f"estimator={est}", f"spe={spe}"], 4, 128, 128,
                                            1, r, img, ()))
        for est, rs in runs.items():
            m = {k: statistics.median(x[k] for x in rs) for k in rs[0]}
            out["spe"][est].append({"x": spe, **m})
            print(f"scaling: {est} spe {spe} {m['render']:.3f}s", file=sys.stderr)
    out["lights"] = {"direct": [], "dms (grouped, max_components 8)": [], "dms (one component per light)": [],
                     "dms, rectangle lights (grouped)": [], "dms, rectangle lights (one component each)": []}
    # (max_components is at most 64: at 64 lights two of them share a component.)
    for n in ([1, 4] if args.smoke else [1, 2, 4, 8, 16, 32, 64]) if "lights" in series else []:
        spheres = scaling_scene(os.path.join(d, f"lights-{n}.xml"), lights=n)
        rects = scaling_scene(os.path.join(d, f"rect-lights-{n}.xml"), lights=n, light_shape="rectangle")
        grouped, each = ["estimator=mis", "spe=16"], ["estimator=mis", "spe=16", f"max_components={min(n + 1, 64)}"]
        for name, sc, integ, params in (("direct", spheres, "direct", []),
                                        ("dms (grouped, max_components 8)", spheres, "dms", grouped),
                                        ("dms (one component per light)", spheres, "dms", each),
                                        ("dms, rectangle lights (grouped)", rects, "dms", grouped),
                                        ("dms, rectangle lights (one component each)", rects, "dms", each)):
            r = timed(sc, integ, params, 4, 128, 128)
            out["lights"][name].append({"x": n, **r})
        print(f"scaling: {n} lights", file=sys.stderr)
    out["triangles"] = {b: [] for b in backends}
    for n in ([1000, 10000] if args.smoke else [1000, 10000, 100000, 1000000, 10000000]) if "triangles" in series else []:
        mesh = os.path.join(d, f"torus-{n}.ply")
        if not os.path.exists(mesh):
            torus_ply(mesh, n)
        sc = scaling_scene(os.path.join(d, f"torus-{n}.xml"), mesh=mesh)
        for b, binary in backends.items():
            r = timed(sc, "direct", [], 4, 128, 128, ["--accel", b], binary)
            out["triangles"][b].append({"x": n, **r})
            print(f"scaling: {n} triangles, {b}: load {r['load']:.2f}s (BVH {r['bvh']:.2f}s), "
                  f"render {r['render']:.3f}s, peak {r['peak_rss'] / 2**20:.0f} MiB", file=sys.stderr)
    out["rays"] = {}
    if "rays" in series:
        out["rays"] = ray_throughput(args, backends)
    return out


def ray_throughput(args, backends):
    """Rays per second of each intersection backend alone (`examples/trace.rs`: camera rays,
    diffuse bounces, shadow segments from every hit, checked against brute force where the
    scene is small), per scene: {scene: [{backend, build, camera, bounce, shadow}]}."""
    builtin = os.path.join(REPO, "scenes", "builtin")
    cases = [("cbox", os.path.join(SHARED, "scenes", "cornell-box", "scene.xml"), ["-D", "integrator=path"]),
             ("room", os.path.join(builtin, "room.xml"), []),
             ("bunny", os.path.join(builtin, "buddha.xml"),
              ["-D", "statue=" + os.path.join(SHARED, "meshes", "bunny.ply")])]
    if args.smoke:
        cases = cases[:1]
    trace = os.path.join(REPO, "target", "release", "examples", "trace")
    cmd = ["cargo", "build", "--release", "-q", "-p", "ocv-render", "--example", "trace"]
    if "embree" in backends:
        trace = os.path.join(REPO, "target", "embree", "release", "examples", "trace")
        cmd += ["--features", "ocv-render/embree", "--target-dir", os.path.join(REPO, "target", "embree")]
    # Built even with --no-build: cargo does nothing when it is up to date, and a stale
    # binary from an older checkout would print another format.
    subprocess.run(cmd, cwd=REPO, check=True)
    out = {}
    for name, file, extra in cases:
        if not os.path.exists(file):
            print(f"rays: skipping {name}: {file} is missing", file=sys.stderr)
            continue
        p = subprocess.run([trace, file, *extra, "--repeats", "1" if args.smoke else "5"],
                           capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"examples/trace failed on {name}:\n{p.stdout}{p.stderr}")
        rows = []
        for line in p.stdout.splitlines():
            m = re.match(r"^(\w+)\s+([0-9.]+) s\s+([0-9.]+)\s+([0-9.]+)\s+([0-9.]+)\s+(\[[0-9, ]+\])(.*)$", line)
            if m:
                rows.append({"backend": m.group(1), "build": float(m.group(2)), "camera": float(m.group(3)),
                             "bounce": float(m.group(4)), "shadow": float(m.group(5)), "hits": m.group(6),
                             "verdict": m.group(7).strip()})
        if not rows:
            sys.exit(f"examples/trace printed no backend line for {name}:\n{p.stdout}")
        out[name] = rows
        print(f"rays: {name}: " + ", ".join(f"{r['backend']} {r['camera']:.2f} Mrays/s" for r in rows),
              file=sys.stderr)
    return out


def scaling_markdown(sc, plot_name, date=None, series_dates=None, section_date=None):
    """The scaling section; a series run on another day than `section_date` (the
    section's) names its own in its caption."""
    when = f"; run on {date}" if date else ""

    def own_date(series):
        d = (series_dates or {}).get(series)
        return f" Run on {d}." if d and d != section_date else ""

    lines = [f"## Scaling (`ocv` alone, 1 thread{when})", "",
             f"![scaling]({plot_name})", ""]
    if sc["pixels"]:
        lines += ["Time against pixels (shared Cornell box, `direct`, 16 spp):", "",
                  "| pixels | render | per megapixel |", "|---:|---:|---:|"]
    for r in sc["pixels"]:
        lines.append(f"| {r['x']} | {r['render']:.3f} s | {r['render'] / r['x'] * 1e6:.2f} s |")
    # Older runs timed mis and ocv only.
    ests = [e for e in sc["spe"] if sc["spe"][e]]
    if "mis" in ests:
        others = [e for e in ests if e != "mis"]
        lines += ["", "Time against samples per estimate (`dms`, Cornell box 128², 4 spp), and OCV's overhead "
                  "over balance MIS at equal samples:", "",
                  "| SPE | " + " | ".join(ests) + " | " + " | ".join(f"{e} / mis" for e in others) + " |",
                  "|---:|" + "---:|" * (len(ests) + len(others))]
        for i, m in enumerate(sc["spe"]["mis"]):
            rows = [sc["spe"][e][i] for e in others]
            lines.append(f"| {m['x']} | " + " | ".join(f"{sc['spe'][e][i]['render']:.3f} s" for e in ests) + " | "
                         + " | ".join(f"{r['render'] / m['render']:.3f}" for r in rows) + " |")
    names = list(sc["lights"])
    if sc["lights"][names[0]]:
        lines += ["", "Time against the number of lights (small sphere lights, and where named small square "
              "ones, 128², 4 spp; `dms` with SPE 16, balance MIS)." + own_date("lights"), "", "| lights | " + " | ".join(names) + " |", "|---:|" + "---:|" * len(names)]
    for i, r in enumerate(sc["lights"][names[0]]):
        lines.append(f"| {r['x']} | " + " | ".join(f"{sc['lights'][n][i]['render']:.3f} s" for n in names) + " |")
    if any(sc["triangles"].values()):
        lines += ["", "Triangles (a torus over a floor, 128², 4 spp, `direct`); bytes per triangle are the growth "
              "of memory over the smallest mesh, per added triangle: at the peak (during the BVH build) and "
              "resident once loaded (what rendering holds):", "",
              "| backend | triangles | load | BVH build | BVH per M triangles | render | peak memory | bytes / triangle at peak | resident after load | bytes / triangle loaded |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for b, rows in sc["triangles"].items():
        if not rows:
            continue
        base = rows[0]
        for r in rows:
            def per(key):
                v = (r[key] - base[key]) / (r["x"] - base["x"]) if r["x"] > base["x"] else float("nan")
                return "—" if v != v else f"{v:.0f}"
            loaded = r.get("loaded_rss", float("nan"))
            base.setdefault("loaded_rss", float("nan"))
            r.setdefault("loaded_rss", float("nan"))
            lines.append(f"| {b} | {r['x']} | {r['load']:.2f} s | {r['bvh']:.3f} s | "
                         f"{r['bvh'] / r['x'] * 1e6:.2f} s | {r['render']:.3f} s | "
                         f"{r['peak_rss'] / 2**20:.0f} MiB | {per('peak_rss')} | "
                         f"{'—' if loaded != loaded else f'{loaded / 2**20:.0f} MiB'} | {per('loaded_rss')} |")
    if sc.get("rays"):
        lines += ["", "Rays per second of the intersection backends alone (`examples/trace.rs`, 1 thread, best of "
                  "5; the camera rays of the film, a cosine-distributed bounce from every hit and a shadow "
                  "segment from every hit to a random point in the scene's bounds; `brute` is the brute-force "
                  "reference, run where the scene is small: obvhs's hit counts must equal its, Embree's are "
                  "reported):", "",
                  "| scene | backend | build | camera Mrays/s | bounce Mrays/s | shadow Mrays/s | hits (camera, bounce, shadow) |",
                  "|---|---|---:|---:|---:|---:|---|"]
        for scene, rows in sc["rays"].items():
            for r in rows:
                lines.append(f"| {scene} | {r['backend']} | {r['build']:.3f} s | {r['camera']:.2f} | "
                             f"{r['bounce']:.2f} | {r['shadow']:.2f} | {r.get('hits', '')} {r.get('verdict', '')} |")
    lines.append("")
    return "\n".join(lines)


def scaling_plot(sc, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 4, figsize=(16, 3.8))
    x = [r["x"] for r in sc["pixels"]]
    if x:
        ax[0].loglog(x, [r["render"] for r in sc["pixels"]], "o-", label="direct, 16 spp")
        ax[0].loglog(x, [sc["pixels"][0]["render"] * v / x[0] for v in x], "k:", label="linear")
    ax[0].set(xlabel="pixels", ylabel="render time (s)", title="pixels")
    for est, rows in sc["spe"].items():
        ax[1].loglog([r["x"] for r in rows], [r["render"] for r in rows], "o-", label=est)
    ax[1].set(xlabel="samples per estimate", title="SPE (dms, 128², 4 spp)")
    for name, rows in sc["lights"].items():
        ax[2].loglog([r["x"] for r in rows], [r["render"] for r in rows], "o-", label=name)
    ax[2].set(xlabel="lights", title="lights (128², 4 spp)")
    for b, rows in sc["triangles"].items():
        ax[3].loglog([r["x"] for r in rows], [r["render"] for r in rows], "o-", label=f"{b} render")
        ax[3].loglog([r["x"] for r in rows], [max(r["bvh"], 1e-4) for r in rows], "s--", label=f"{b} BVH build")
    ax[3].set(xlabel="triangles", title="triangles (128², 4 spp)")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path + ".tmp.png", dpi=80)
    os.replace(path + ".tmp.png", path)

# ---------------------------------------------------------------- driver

OVERHEAD_ESTIMATORS = ["mis", "ocv", "ocv-carry"]


def instructions(cmd):
    """Instructions the command `cmd` (a [`render_cmd`]) executes, counted by callgrind."""
    cmd = ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", *cmd]
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    m = re.search(r"Collected\s*:\s*([0-9]+)", proc.stderr)
    if proc.returncode != 0 or not m:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr[-3000:]}")
    return int(m.group(1))


def overhead(args, ocv):
    """OCV's overhead over balance MIS at equal samples, in instructions: `dms` on the shared
    Cornell box, each estimator's render share (a run at 2k spp less one at k spp, so that
    loading and a pixel's first-pass pool allocation cancel), at SPE 1, 4, 16 and 64.
    Instructions, not time: on a shared machine time moves by more than the few percent
    measured. Without valgrind: None, with a message."""
    import shutil
    if not shutil.which("valgrind"):
        print("no overhead series: valgrind is not installed (apt-get install valgrind)", file=sys.stderr)
        return None
    cbox = os.path.join(SHARED, "scenes", "cornell-box", "scene.xml")
    img = os.path.join(args.out, "overhead.exr")
    # (SPE, image side, spp of the shorter run): 128² at SPE 1 and 4, 64² above (a run of
    # 2k spp at SPE 64 renders 64 × 2k samples a pixel).
    plan = [(1, 32, 1)] if args.smoke else [(1, 128, 4), (4, 128, 4), (16, 64, 4), (64, 64, 4)]
    rows = []
    for spe, side, k in plan:
        row = {"x": spe, "size": side, "spp": [k, 2 * k]}
        for est in OVERHEAD_ESTIMATORS:
            counts = [instructions(render_cmd(ocv, cbox, {}, "dms", [f"estimator={est}", f"spe={spe}"], n, side,
                                              side, 1, 0, img)) for n in (k, 2 * k)]
            row[est] = counts[1] - counts[0]
        rows.append(row)
        print(f"overhead: spe {spe} " + ", ".join(
            f"{e} {100 * (row[e] / row['mis'] - 1):+.2f}%" for e in OVERHEAD_ESTIMATORS[1:]), file=sys.stderr)
    return rows


def overhead_markdown(rows, date=None):
    ests = OVERHEAD_ESTIMATORS[1:]
    when = f" (run on {date})" if date else ""
    lines = ["## OCV's overhead over balance MIS at equal samples", "",
             f"Render instructions{when}, counted by callgrind (`tools/bench.py --part overhead`): `dms` on the "
             "shared Cornell box, 1 thread, each estimator's render share — a run at 2k spp less one at k spp, "
             "so that loading and the pixels' first-pass pool allocation cancel. Instructions, not time: the "
             "shared machine moves by more than these few percent (the target: ≤ 3%).", "",
             "| SPE | image | spp | mis | " + " | ".join(ests) + " | " + " | ".join(f"{e} over mis" for e in ests)
             + " |", "|---:|---:|---:|---:|" + "---:|" * (2 * len(ests))]
    for r in rows:
        lines.append(f"| {r['x']} | {r['size']}² | {r['spp'][1]} − {r['spp'][0]} | {r['mis'] / 1e6:.1f} M | "
                     + " | ".join(f"{r[e] / 1e6:.1f} M" for e in ests) + " | "
                     + " | ".join(f"{100 * (r[e] / r['mis'] - 1):+.2f}%" for e in ests) + " |")
    return "\n".join(lines) + "\n"


def machine():
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} logical cores, {platform.system()} {platform.release()}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--scenes", help="comma-separated names (default: all)")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ref-factor", type=int, default=16, help="reference spp = this × the scene's spp")
    ap.add_argument("--out", default=os.path.join(REPO, "target", "bench"), help="BENCH_DIR (images, reference cache)")
    ap.add_argument("--doc", default=os.path.join(REPO, "docs", "benchmarks.md"),
                    help="the Markdown report to (re)write; '-' for none")
    ap.add_argument("--no-build", action="store_true")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--smoke", action="store_true", help="tiny images, one repeat, no report: checks the program")
    ap.add_argument("--part", choices=["all", "peers", "scaling", "overhead"], default="all",
                    help="peers: the comparison with Mitsuba 3; scaling: ocv's scaling series; overhead: "
                         "OCV's overhead over MIS in instructions (needs valgrind)")
    ap.add_argument("--scaling-repeats", type=int, default=3)
    ap.add_argument("--series", default="pixels,spe,lights,triangles,rays", help="which scaling series to run")
    ap.add_argument("--embree", choices=["auto", "yes", "no"], default="auto",
                    help="also measure the Embree backend in the scaling series (auto: when libembree is installed)")
    ap.add_argument("--from-json", metavar="BENCH_JSON",
                    help="rewrite the report from a saved bench.json (several: comma-separated, later "
                         "files' parts replacing earlier ones') without measuring")
    args = ap.parse_args()
    if args.worker:
        return worker(args.worker)
    if args.from_json:
        report = {}
        for path in args.from_json.split(","):
            with open(path) as f:
                part = json.load(f)
            for k, v in part.items():
                if k in ("overhead", "results") and not v and report.get(k):
                    # A part this file did not measure keeps the earlier file's.
                    continue
                if k == "overhead" and v:
                    report["overhead_date"] = part.get("date")
                if k == "scaling" and v:
                    # The scaling tables may come from an earlier run than the comparison,
                    # and a series from a later run than the others (its table says so).
                    for series, rows in v.items():
                        if (any(rows.values()) if isinstance(rows, dict) else rows):
                            report.setdefault("scaling_date", part.get("date"))
                            report.setdefault("series_dates", {})[series] = part.get("date")
                if k == "scaling" and v and report.get("scaling"):
                    for series, rows in v.items():
                        if (any(rows.values()) if isinstance(rows, dict) else rows):
                            report["scaling"][series] = rows
                elif k == "results" and report.get("results"):
                    # Scene by scene: a later file's measurement of a scene replaces it.
                    order = [r["scene"] for r in report["results"]]
                    rows = {r["scene"]: r for r in report["results"]}
                    for r in v:
                        if r["scene"] not in rows:
                            order.append(r["scene"])
                        rows[r["scene"]] = r
                    report["results"] = [rows[n] for n in order]
                elif k != "scaling" or v or "scaling" not in report:
                    report[k] = v
        return write_report(report, args)
    if args.smoke:
        args.repeats, args.ref_factor, args.doc = 1, 4, "-"
        args.out = os.path.join(REPO, "target", "bench-smoke")
    os.makedirs(os.path.join(args.out, "ref"), exist_ok=True)
    if not args.no_build:
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "ocv-cli"], cwd=REPO, check=True)
    ocv = os.path.join(REPO, "target", "release", "ocv")
    backends = {"obvhs": ocv}
    want_embree = args.embree == "yes" or (args.embree == "auto" and os.path.exists("/usr/include/embree3/rtcore.h"))
    if want_embree and args.part in ("all", "scaling"):
        if not args.no_build:
            subprocess.run(["cargo", "build", "--release", "-q", "-p", "ocv-cli", "--features", "ocv-cli/embree",
                            "--target-dir", os.path.join(REPO, "target", "embree")], cwd=REPO, check=True)
        embree_ocv = os.path.join(REPO, "target", "embree", "release", "ocv")
        if os.path.exists(embree_ocv):
            backends["embree"] = embree_ocv
        else:
            print(f"no Embree backend in the scaling series: {embree_ocv} is not built", file=sys.stderr)
    threads = [int(t) for t in args.threads.split(",")]
    variants = [v for v in args.variants.split(",") if v]
    wanted = set(args.scenes.split(",")) if args.scenes else None
    todo = [s for s in scenes(args.out, args.smoke) if wanted is None or s[0] in wanted]
    if wanted and len(todo) != len(wanted):
        known = ", ".join(s[0] for s in scenes(args.out, args.smoke))
        sys.exit(f"unknown scene in --scenes {args.scenes}; the scenes are {known}")

    if args.part in ("scaling", "overhead"):
        todo = []
    workers = {v: Worker(v) for v in variants} if todo else {}
    results = []
    try:
        for (name, file, defines, integ, params, spp, width, height, note) in todo:
            if not os.path.exists(file):
                print(f"skipping {name}: {file} is missing", file=sys.stderr)
                continue
            if name == "bunny-1m" and not os.path.exists(defines["statue"]):
                src = os.path.join(SHARED, "meshes", "bunny.ply")
                if not os.path.exists(src):
                    print(f"skipping {name}: {src} is missing", file=sys.stderr)
                    continue
                n = subdivided_bunny(src, defines["statue"])
                print(f"wrote {defines['statue']} ({n} triangles)", file=sys.stderr)
            if name.startswith("bunny") and not os.path.exists(defines["statue"]):
                print(f"skipping {name}: {defines['statue']} is missing", file=sys.stderr)
                continue
            ref = os.path.join(args.out, "ref", f"{name}-{spp * args.ref_factor}spp-{width}x{height}-"
                               f"{settings_hash(file, defines, integ, params)}.exr")
            if not os.path.exists(ref):
                print(f"{name}: reference at {spp * args.ref_factor} spp", file=sys.stderr)
                ocv_render(ocv, file, defines, integ, params, spp * args.ref_factor, width, height,
                           os.cpu_count(), 7777, ref)
            row = {"scene": name, "note": note, "spp": spp, "integrator": integ, "params": params,
                   "width": width, "height": height, "runs": {}}
            for t in threads:
                runs = {"ocv": []}
                runs.update({v: [] for v in variants})
                for rep in range(args.repeats):
                    img = os.path.join(args.out, f"{name}-t{t}-ocv.exr")
                    runs["ocv"].append(ocv_render(ocv, file, defines, integ, params, spp, width, height, t, rep, img))
                    if rep == 0:
                        runs["ocv"][0]["rel_mse"] = rel_mse(img, ref)
                    for v, w in workers.items():
                        img = os.path.join(args.out, f"{name}-t{t}-{v}.exr")
                        r = w.render(file=file, defines=defines, integrator=integ, params=params, spp=spp,
                                     width=width, height=height, threads=t, seed=rep,
                                     output=img if rep == 0 else None)
                        if rep == 0:
                            r["rel_mse"] = rel_mse(img, ref)
                        runs[v].append(r)
                    line = ", ".join(f"{k} {v[-1]['render']:.3f}s" for k, v in runs.items())
                    print(f"{name} {t} thread(s), repeat {rep + 1}/{args.repeats}: {line}", file=sys.stderr)
                row["runs"][t] = runs
            results.append(row)
    finally:
        for w in workers.values():
            w.close()
    sc = scaling(args, ocv, backends) if args.part in ("all", "scaling") else None
    ov = overhead(args, ocv) if args.part in ("all", "overhead") else None
    report = {"date": datetime.date.today().isoformat(), "machine": machine(), "repeats": args.repeats,
              "ref_factor": args.ref_factor, "variants": variants, "results": results, "scaling": sc,
              "overhead": ov}
    if args.part == "overhead":
        # Only its own numbers, so that merging it (--from-json) keeps the other runs' settings.
        report = {"date": report["date"], "machine": report["machine"], "overhead": ov}
    with open(os.path.join(args.out, "bench.json"), "w") as f:
        json.dump(report, f, indent=1)
    write_report(report, args)
    if args.smoke:
        check_smoke(report, variants, todo, args.part)


def check_smoke(report, variants, todo, part):
    """Fails unless every scene and series of `part` produced finite, positive numbers."""
    bad = []
    names = [r["scene"] for r in report.get("results", [])]
    if names != [t[0] for t in todo]:
        bad.append(f"scenes measured {names}, expected {[t[0] for t in todo]}")
    for row in report.get("results", []):
        for t, runs in row["runs"].items():
            for who in ["ocv"] + variants:
                r = runs[who][0]
                for k in ("render", "rel_mse"):
                    if not (r.get(k, -1) > 0 and r[k] < float("inf")):
                        bad.append(f"{row['scene']} {t} thread(s) {who}: {k} = {r.get(k)}")
    for series, rows in (report.get("scaling") or {}).items():
        if series == "rays":
            if not rows or not all(r and all(x["camera"] > 0 and x["shadow"] > 0 for x in r) for r in rows.values()):
                bad.append("scaling series rays is incomplete")
            continue
        groups = rows.values() if isinstance(rows, dict) else [rows]
        if not all(g and all(r["render"] > 0 for r in g) for g in groups):
            bad.append(f"scaling series {series} is incomplete")
    ov = report.get("overhead")
    if part in ("all", "overhead") and ov is None:
        bad.append("no overhead series: it needs valgrind (apt-get install valgrind)")
    elif part in ("all", "overhead") and not all(r[e] > 0 for r in ov for e in OVERHEAD_ESTIMATORS):
        bad.append(f"the overhead series is incomplete: {ov}")
    if bad:
        sys.exit("the benchmark smoke run failed:\n  " + "\n  ".join(bad))
    print("benchmark smoke run: every scene and series measured", file=sys.stderr)


def write_report(report, args):
    sc = report.get("scaling")
    # (A run of `--part overhead` alone holds no comparison: its section only.)
    md = markdown(report, report.get("variants", VARIANTS)) if "results" in report else ""
    if sc:
        doc_dir = os.path.dirname(os.path.abspath(args.doc)) if args.doc != "-" else args.out
        plot = os.path.join(doc_dir, "images", "bench-scaling.png")
        os.makedirs(os.path.dirname(plot), exist_ok=True)
        scaling_plot(sc, plot)
        date = report.get("scaling_date")
        md += "\n" + scaling_markdown(sc, os.path.relpath(plot, doc_dir),
                                       date if date and date != report.get("date") else None,
                                       report.get("series_dates"), date or report.get("date"))
    if report.get("overhead"):
        date = report.get("overhead_date")
        md += "\n" + overhead_markdown(report["overhead"], date if date and date != report.get("date") else None)
    print(md)
    if args.doc != "-":
        tmp = args.doc + ".tmp"
        with open(tmp, "w") as f:
            f.write(md)
        os.replace(tmp, args.doc)
        print(f"wrote {args.doc}", file=sys.stderr)


def med(runs, key):
    vals = [r[key] for r in runs if key in r]
    return statistics.median(vals) if vals else float("nan")


def fmt(seconds):
    return "—" if seconds != seconds else f"{seconds:.2f} s"


def markdown(report, variants):
    lines = [
        "# Benchmarks: `ocv` against Mitsuba 3",
        "",
        f"Regenerated by `tools/bench.py` on {report['date']}, {report['machine']}. The machine is shared;",
        "compare ratios within one table, not absolute times across runs. Each time is the median of",
        f"{report['repeats']} repeats, the renderers taking turns; render time only (loading and",
        "Mitsuba's kernel compilation are in their own columns). relMSE is against an `ocv` reference",
        f"at {report['ref_factor']}× the samples (same estimator, so the errors should agree).",
        "*ocv at equal error* is the speed-up once the image's error is counted too: Mitsuba's",
        "render time × relMSE over `ocv`'s (relMSE falls as 1/time, so this is the ratio of the",
        "times each needs for the same relMSE; above 1, `ocv` gets there first).",
        "",
        "| scene | spp | threads | ocv render | " + " | ".join(f"{v} render" for v in variants)
        + " | " + " | ".join(f"ocv speed-up vs {v}" for v in variants)
        + " | " + " | ".join(f"ocv at equal error vs {v}" for v in variants)
        + " | ocv load | " + " | ".join(f"{v} load / first" for v in variants)
        + " | relMSE ocv | " + " | ".join(f"relMSE {v}" for v in variants) + " |",
        "|" + "---|" * (6 + 5 * len(variants)),
    ]
    if not report["results"]:
        lines = lines[:3] + ["", "(The comparison with Mitsuba 3 was not run.)", ""]
    for row in report.get("results", []):
        for t, runs in row["runs"].items():
            o = med(runs["ocv"], "render")
            cells = [row["scene"], str(row["spp"]), str(t), f"{o:.3f} s"]
            cells += [f"{med(runs[v], 'render'):.3f} s" for v in variants]
            cells += [f"**{med(runs[v], 'render') / o:.2f}×**" for v in variants]
            err = runs["ocv"][0]["rel_mse"]
            cells += [f"**{med(runs[v], 'render') * runs[v][0]['rel_mse'] / (o * err):.2f}×**"
                      for v in variants]
            cells.append(f"{med(runs['ocv'], 'load'):.2f} s")
            cells += [f"{fmt(med(runs[v], 'load'))} / {fmt(med(runs[v], 'first'))}" for v in variants]
            cells.append(f"{runs['ocv'][0]['rel_mse']:.3g}")
            cells += [f"{runs[v][0]['rel_mse']:.3g}" for v in variants]
            lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Where `ocv`'s time goes (`perf record`, Cornell box, `direct`, 1 thread, 2026-12-17): BVH "
              "traversal with its inlined triangle tests 37%, the surface interaction of a hit (barycentrics, "
              "normals, frame) 15%, splatting 5%, BSDF and emitter sampling, random numbers and the integrator "
              "the rest; on the rough-plastic scenes the BSDF itself (eval, pdf, microfacet sampling) is about "
              "25%. Every step is scalar f64, one ray at a time; `llvm_ad_rgb` runs the whole integrator 8 "
              "rays wide in f32 over Embree, and `scalar_rgb` runs f32 over Embree. Closing the gap to "
              "`llvm_ad_rgb` needs that kind of redesign (packets or a wavefront of rays, f32 geometry with "
              "error bounds), not a tweak.", "",
              "What was tried on 2026-12-17 (second session), measured by valgrind's instruction counts (the "
              "machine's timings varied ±20% that evening) and by `examples/trace.rs`:", "",
              "- *Kept:* a BSDF-sampled ray of `direct` and `dms` computes its hit's surface only when the hit "
              "shape emits; the splat evaluates the filter's x weights once per sample; a sphere light's density "
              "decides the direction without a square root. Images bit-identical; instructions per render "
              "−2.2% (Cornell box, `direct`), −5.7% (veach-plates, `dms`), −0.6% (room, `dms`).", 
              "- *Fixed:* obvhs lost hits within about 10⁻⁵ of a ray's origin (rays leaving a room's corner: 15 "
              "of 786k bounce rays in the Cornell box escaped); its traversal now starts a little behind the "
              "origin, and every ray of `examples/trace.rs` agrees with brute force.",
              "- *Rejected:* our own 4-wide BVH with f32x4 slab tests (the `wide` crate), with and without a "
              "conservative f32 pre-test of each leaf's four triangles: it agreed with brute force but traced "
              "5–25% fewer rays per second than obvhs on the Cornell box, the room and the bunny, and built "
              "1.5× slower (see ARCHITECTURE.md, choices rejected). Embree traces 1.2–2× more rays per second "
              "than obvhs here (table below), which bounds what any scalar BVH change buys: intersection is "
              "about half of a render.", "",
              "What was done on 2026-12-18 (images identical throughout):", "",
              "- *OCV's per-estimate cost:* `ocv render` computed the AOVs (OCV's fitted coefficients, a second "
              "splat per sample) on every render and dropped them without `--aov`: 2/3 of OCV's instruction "
              "overhead over MIS at SPE 1. Now only with `--aov`. Fits of up to four regressors run on stack "
              "arrays (the same operations in the same order; a unit test compares them with the general path "
              "bit for bit), and a pixel's pool is boxed, its sums in 3 allocations instead of 7. Against the "
              "binary before, same run, 9 repeats (SPE 64: 5), Cornell box `dms` 128², 4 spp: `ocv` / `mis` "
              "1.197 / 1.088 / 1.037 / 1.022 → 1.032 / 1.022 / 1.014 / 1.013 at SPE 1 / 4 / 16 / 64, "
              "`ocv-carry` / `mis` 1.328 / 1.161 / 1.067 / 1.024 → 1.194 / 1.102 / 1.043 / 1.032 (±1% is "
              "noise). The SPE table below is bench.py's own run of the new binary. Holding the pool's sums "
              "inline (no allocation per pixel) saved instructions but was slower (1.34× against 1.20× at "
              "SPE 1): the larger pools cost more in page faults than the allocations they saved.",
              "- *Loading:* the PLY reader formatted an error message for every number it read (`ok_or`'s "
              "argument is evaluated on success too) and allocated a vector per face. Loading the "
              "1.1M-triangle bunny scene without its BVH: 0.85 → 0.51 s (median of 5, alternating), "
              "11.2 → 7.2 G instructions. `clippy::or_fun_call` is now on for the workspace.",
              "- *BVH peak memory:* since the 2026-12-17 review the build held the padded boxes twice (338 MiB "
              "peak on the 1M torus); once again now (315 MiB, the table below).",
              "- *BVH build time:* this run, on a quiet machine, measured 0.76–0.87 s per million triangles at "
              "1M and 10M; the 2026-12-17 run measured 1.37–1.50 with the same build code on a busier machine "
              "(its 10M-triangle load took 23.4 s, this one 11.2 s).", "",
              "What was done on 2026-12-18 (second session):", "",
              "- *The stratified sampler's 2D draws are multi-jittered* (Kensler 2013's construction): one "
              "sample per cell of the √n × √n grid Mitsuba 3 uses and one per each of the n strata of either "
              "axis. The Mitsuba comparison above is this session's run: on bunny, checkers and bunny-1m `ocv`'s "
              "relMSE is 0.47–0.61× Mitsuba's at equal spp (before: 1.8–2×, when the two numbers of a 2D draw "
              "were stratified separately; Mitsuba's grid alone, tried on 2026-12-17, matched Mitsuba but has "
              "only √n strata per axis, and the image mean of a 24 × 24 Cornell box at 4 spp, set by the "
              "light's axis-aligned edge pixels, varied 1.7× as much across 24 seeds: std 0.0109 against 0.0063; "
              "multi-jittered 0.0071). That is what the *ocv at equal error* columns show: ahead of `scalar_rgb` "
              "on those three scenes.",
              "- *Per sample (images bit-identical):* x86-64-v2 code (SSE4.1's `roundsd` makes `floor` one "
              "instruction; `.cargo/config.toml`), a BSDF's value and density in one call (`eval_pdf`: the "
              "rough BSDFs share the half vector, `D(m)`, `T(cos θ)` and textured roughness, wrappers call "
              "their nested BSDF once), and sphere lights sampled without uv. Instructions of whole runs "
              "(1 spp, loading included), against the binary before: checkers `direct` 1.242 → 1.137 G, "
              "veach-plates `dms` 4.347 → 3.875 G, bunny `direct` 1.558 → 1.449 G, Cornell box `direct` "
              "526 → 494 M. `target-cpu=native` (AVX2, FMA) would take 8% more but stops on CPUs without "
              "them.", "",
              "What was done on 2026-12-18 (third session):", "",
              "- *The Mitsuba comparison above is this session's second run*, after `direct` and `path` began "
              "choosing their emitters stratified by emitter and partial multi-jittered grids were fixed. Its "
              "references were rendered again (16× the spp, this binary). `ocv` is 0.62–0.90× `scalar_rgb` and "
              "0.20–0.49× `llvm_ad_rgb` per sample, and at equal error ahead of `scalar_rgb` on bunny, checkers "
              "and bunny-1m (1.04–1.61×). The first run, an hour earlier (`2026-12-18-peers3.json`), gave "
              "0.62–0.90×, 0.19–0.57× and 1.06–1.68×; its `ocv` renders ran 5–15% slower than the same binary "
              "alone (checkers 5.2–5.7 s in the run, 4.86–4.90 s alone), and so did Mitsuba's (checkers "
              "`scalar_rgb` 3.69 s there, 3.37 s in the second run): the machine, not the code, and not "
              "Dr.Jit's thread pool (an `ocv` render right after an `llvm_ad_rgb` one takes the same time as "
              "after a 2 s pause: Cornell box 3.715 against 3.729 s, checkers 4.884 against 4.880 s, medians "
              "of 5–6 alternating repeats). The four binaries since the previous "
              "comparison (c9e07eb, 84389e5, 8d21a58 and this one) take the same time alone on checkers "
              "(4.84–4.90 s, 3 alternating repeats each). So checkers' drop from 0.75× to 0.64× `scalar_rgb` "
              "is the machine, not the code, and the stratified emitter choice costs nothing measurable.",
              "- *Where checkers' time goes* (`perf record`, `direct`, 1 thread): the rough plastic's "
              "`eval_pdf` 12%, the multi-jittered sampler 11%, the BVH (traversal and f64 triangle tests, "
              "nearest and shadow rays) 22%, emitter sampling 10%, splatting 4%. A division-free sampler "
              "(Lemire's exact remainder for the grid's four sizes) measured 1.045× slower and was not kept: "
              "32-bit division is cheap on this CPU, and setting up the divisors for every sample was not.",
              "- *Memory:* the BVH build runs obvhs's steps itself (PLOC, reinsertion, conversion, with "
              "the same settings, so the same BVH). It frees the primitive boxes before the conversion and "
              "keeps no (shape, primitive) table. A mesh builds its area CDF (8 B per triangle) on its first "
              "area sample, so a mesh that emits nothing never holds it. 10M-triangle torus: peak 3024 → "
              "2678 MiB (316 → 280 B per triangle), resident 76 → 68 B; 1M: peak 315 → 299 MiB (319 → "
              "304 B), resident 103 → 95 B. Where the rest goes at 1M triangles (valgrind's massif):\n"
              "  - the conversion's decision table, 112 MB (56 B per binary node);\n"
              "  - the binary BVH, 96 MB;\n"
              "  - PLOC's two node buffers and its Morton codes, about 100 MB;\n"
              "  - the mesh, 44 B per triangle (f64 positions and normals, indices, the area CDF).\n"
              "  ≤ 100 B per triangle at the peak needs a builder of our own, or a build in chunks: no "
              "setting of obvhs gets there. The table's Embree rows are the previous run's.",
              "- *`dms`:* no per-call zeroing of 64-entry arrays. −1.3% of a render's instructions; the time "
              "change is within the noise.",
              "- *How much is the intersector:* `ocv --accel embree` against `ocv` (obvhs), same binary "
              "otherwise, 1 thread, alternating, median of 3, outside the table's run. Embree was faster by "
              "1.105× on cbox, 1.216× on bunny, 1.010× on veach-plates, 1.014× on checkers, 1.311× on "
              "bunny-1m and 1.146× on cbox-path. Set against this table's `scalar_rgb` times (another run, "
              "so an estimate), `ocv` over Embree would be about 0.70× (checkers) to 0.99× (cbox) "
              "`scalar_rgb`, which also traces with Embree. So the rest of the gap is shading, sampling "
              "and splatting in scalar f64, not the BVH.",
              "- *Tried, not kept:* deferring the division of the f64 triangle test past a clear miss "
              "(bit-identical; bunny 0.999×).", "",
              "What was done on 2026-12-18 (fourth session):", "",
              "- *A chunked BVH build for large scenes* (6a6002a). From 2¹⁸ primitives, the primitives are "
              "sorted by the Morton code of their box centres (large ones, over 1/32 of the scene along an "
              "axis, apart) and cut into Morton cells of at most 2¹⁵. Each cell is built alone with obvhs's "
              "steps, its nodes appended to the final array, and a small CWBVH over the cells' boxes is laid "
              "out on top with each leaf replaced by its cell's root, so traversal still walks one CWBVH. "
              "The conversion's node array, reserved at one node per primitive, is shrunk to what it uses. "
              "The triangle table below is this run (its Embree rows are the earlier run's). Peak of the "
              "whole process over triangles: 1M torus 299 → 92 MiB (304 → 97 B per triangle), 10M 2678 → "
              "669 MiB (280 → 70 B); the table's growth over the smallest mesh reads 86 and 69 B, so the "
              "≤ 100 B target is met from 1M triangles. Below 2¹⁸ the build is as before (100k triangles: "
              "274 B per triangle, 36 MiB in all). The BVH also builds faster in chunks: 0.45–0.47 s per "
              "million triangles. Images bit-identical (1M and 10M torus, 100k). The cost is traversal: "
              "render time 1.035× on the 1.1M-triangle bunny and 1.063× on the 1M torus (`direct`, 1 "
              "thread, medians of 5 alternating repeats). Cutting the Morton order into runs of 2¹⁵ instead "
              "of cells cost 1.107× and 1.111×; with cells of at most 2¹⁵, 2¹⁷ and 2¹⁹ the torus took 1.05×, "
              "1.06× and 1.07× (one run of 3), so the loss is the level the cells add above the triangles, "
              "not their number. In instructions of the intersection calls alone (callgrind, 1M torus, "
              "128², 2 spp): one build 127.7 M, chunked 142.7 M (+11.7%), the whole scene as one cell "
              "grafted under a one-leaf top 143.5 M (+12.3%). Stitching each cell's upper three binary "
              "levels into the top's tree before one conversion, the subtrees below converted apart, was "
              "worse (158.2 M, +24%: many of those subtrees are small and each costs a node) and was not "
              "kept. `--accel embree` remains the faster backend on large meshes.",
              "- *The chunks' level removed* (later the same session). Each cell's binary tree is cut into "
              "items, subtrees of at most 2048 primitives (at most 8: single primitives instead), each "
              "converted alone; the binary tree over the cells' boxes, with each cell's levels above its "
              "items under its leaves, is converted last in one piece and the items' roots grafted under "
              "its leaves. Intersection instructions (callgrind, as above): 1M torus 127.7 M (one build) → "
              "130.3 M (+1.8%; the grafted cells: 142.7 M); bunny-1m, 128×256, 1 spp: 216.2 M → 225.3 M "
              "(+4.2%; grafted: 236.0 M, +9.2%). Item sizes 512 to 8192 are within 0.5%, so what is left "
              "is the cells' boundaries. Render time against the build before chunking (5 alternating "
              "repeats, a busy machine): bunny-1m 0.94×, torus 1.03×, within that run's noise. Images "
              "bit-identical (1M and 10M torus, bunny-1m). The triangle table below is this build's, run "
              "on a busy machine (its 1000-triangle render took 0.098 s against 0.058 s in the run before, "
              "so its times are about 1.7× high: BVH 0.73 and 0.82 s per million triangles there); peak "
              "memory is unaffected: 92 MiB at 1M, 664 MiB at 10M. Loading the 10M torus alternately with "
              "the first chunked version: 10.41/11.62, 10.15/11.08, 9.55/9.03 s, within the noise.", "",
              "What was done on 2026-12-18 (fifth session; images bit-identical throughout; every table on "
              "this page is this session's one run, `2026-12-18-full5.json`):", "",
              "- *Emission-only rays look among the emitters first.* A BSDF-sampled ray of `direct` and `dms` "
              "matters only if its first hit emits. It now finds the nearest emitter in a small BVH over the "
              "emitting shapes alone, then asks the scene's BVH one occlusion question up to it (to infinity "
              "under an environment; no ray at all with neither), instead of a nearest hit among everything: "
              "a ray that meets no light is never traced through the scene. Only while the emitters hold at "
              "most 256 primitives (`dms` on a 60k-triangle emissive statue took 1.09× the time that way). "
              "`tests/trace_emission.rs` compares both ways bit for bit on 76k rays. Against the binary "
              "before, `direct`, 1 thread, 3 alternating repeats: Cornell box 1.14×, bunny 1.19×, "
              "veach-plates 1.11×, checkers 1.02×; Cornell box instructions 502.0 → 439.3 M.",
              "- *No shadow ray towards a light the BSDF does not see.* An emitter sample of `direct`, `path` "
              "and `volpath` evaluates the BSDF first and tests visibility only where it is not black "
              "(Mitsuba traces the shadow ray first). On top of the above: `direct` Cornell box 1.025×, "
              "bunny 1.04×, checkers 1.026×; `path` Cornell box 1.04×.",
              "- *Against Mitsuba 3* (the table above): per sample 0.71–1.08× `scalar_rgb` (was 0.62–0.90×), "
              "ahead of it on the Cornell box (1.03× and 1.08×, 1 and 2 threads), and 0.21–0.50× "
              "`llvm_ad_rgb` (was 0.20–0.49×): the `llvm_ad_rgb` target is still missed. At equal error "
              "ahead of `scalar_rgb` on the Cornell box, bunny, checkers and bunny-1m (1.04–1.72×).",
              "- *OCV's overhead grew as the renderer got faster*, as the issue foresaw: `ocv` / `mis` "
              "1.053 / 1.031 / 1.007 / 1.017 at SPE 1 / 4 / 16 / 64 (was 1.032 / 1.029 / 1.018 / 1.020), "
              "`ocv-carry` / `mis` 1.228 / 1.110 / 1.037 / 1.029. The ≤ 3% target holds from SPE 16 "
              "(`ocv`) and SPE 64 (`ocv-carry`).",
              "- *Tried, not kept* (see ARCHITECTURE.md, choices rejected): vertices renumbered in BVH "
              "order (bunny-1m 0.982× the time, but +1.4 s to the 10M torus's load in place, or +88 MiB "
              "peak with a copy); per-pixel pool sums inline (1.6% fewer instructions, 1.11× the time: "
              "larger pools); the pool's shared-intercept sums allocated lazily (0.3% fewer instructions, "
              "same time); mimalloc (1.2% fewer instructions for `ocv-carry` only); `-C "
              "target-cpu=x86-64-v3` (1.01×).", "",
              "What was done on 2026-12-23 (images bit-identical throughout; the tables on this page are "
              "still the 2026-12-18 run):", "",
              "- *A pooled estimator's memory per pixel.* A one-regressor pool (two techniques) holds its "
              "sums inline: one allocation of 240 bytes per pixel instead of three (304 bytes with their "
              "headers); the pixel state holds the adaptive estimators' weight learner boxed (32 bytes "
              "per pixel, was 104). At 4 spp a pooled estimator's cost over MIS is mostly this fresh "
              "memory: `ocv-carry` / `mis` at SPE 1 was 1.22 at 4 spp and 1.10 at 64 spp (Cornell box "
              "`dms`, 256² and 64², 9 alternating repeats). Render instructions (64², 4 spp, SPE 1): "
              "124.2 → 121.8 M, MIS 110.9 M. `tools/bench.py --part scaling --series spe` on the new "
              "binary: `ocv` / `mis` 1.053 / 1.031 / 1.025 / 1.011 and `ocv-carry` / `mis` 1.193 / 1.102 "
              "/ 1.047 / 1.024 at SPE 1 / 4 / 16 / 64 (the 2026-12-18 run: 1.228 / 1.110 / 1.037 / "
              "1.029). The ≤ 3% target is still missed below SPE 16.",
              "- *Tile blocks reused in bands of 256.* A pass held every tile's block (with the filter's "
              "margins, about 1.6× the pixels) until it ended, all fresh memory. Now a band's blocks are "
              "added to the film in tile order, as before, and handed to the next band's tiles. Cornell "
              "box `direct` 512², 4 spp: peak 62 → 41 MB, page faults 23.9k → 15.5k; 2 threads 0.470 → "
              "0.442 s (median of 9 alternating, 1.06×), 1 thread the same (0.868 against 0.870 s).",
              "- *`ocv` of one sample per estimate (SPE 1) is held, not summed:* its free-intercept fit "
              "is exact without sums (slopes exactly 0, the estimate is the sample's value), written as "
              "the solver would, bit for bit. Render instructions, Cornell box `dms` 64², 4 spp: "
              "`ocv` / `mis` 1.045 → 1.022 (113.4 against 110.9 M). Skipping only the solve had saved "
              "0.2%.",
              "- *One-regressor sums fused (second session of the day).* With two techniques (one "
              "regressor, the renderer's usual case) a sample's sums are added inline in the estimator "
              "on the inline store, without `Σy²` where no pool reads it; the free-intercept fit, a "
              "pool's absorb of an estimate and its control-variate estimate run the general code's "
              "operations on the five sums directly. Same sums and solutions bit for bit (a unit test "
              "compares them with the general paths on huge, tiny, near-constant and null samples; "
              "images of every OCV variant identical). Render instructions over `mis`, Cornell box "
              "`dms` (64², 4 spp at SPE 1 and 4; 64², 1 spp at SPE 16; 32², 1 spp at SPE 64): `ocv` "
              "1.022 / 1.035 / 1.030 / 1.028 → 1.022 / 1.022 / 1.017 / 1.015 at SPE 1 / 4 / 16 / 64, "
              "`ocv-carry` 1.101 / 1.054 / 1.038 / 1.029 → 1.082 / 1.040 / 1.026 / 1.018. Render time "
              "(minima of 9 alternating repeats, 256², 4 spp at SPE 1 and 4; 128², 4 spp at SPE 16 and 1 spp at 64): `ocv` / "
              "`mis` 1.018 / 1.028 / 1.007 / 1.013. So `ocv` is within 3% of MIS at every SPE, and "
              "`ocv-carry` from SPE 16 in instructions; in time `ocv-carry` was still +18% at SPE 1 and "
              "+9% at SPE 4 before its pool's paths were fused (4 spp: its per-pixel pools are fresh memory).",
              "- *The BVH's traversal state reused.* obvhs's `ray_traverse` and `ray_traverse_miss` "
              "build a traversal state per ray, zeroing its 256-byte stack; nearest-hit and shadow rays "
              "now run the same `traverse!` loop on a state each thread keeps. Same hits, images "
              "identical (cbox `direct` and `path`, checkers, bunny, veach-plates, room). Render "
              "instructions: Cornell box `direct` −1.3%, `path` −1.0%, checkers −0.5%, bunny −0.6%. "
              "Doing it through a closure over a `RefCell` saved 0.6% and, rearranged, lost 0.3%: the "
              "traversal loop compiled worse inside the closure.",
              "- *A splat's filter constants once (third session of the day).* Each filter evaluation "
              "of a Gaussian computed its cut-off `exp(−r²/2σ²)` again, 8 of a splat's 16 `exp`s; a splat "
              "now takes the filter with its constants computed once. Same weights to the bit (images "
              "identical). Render instructions: Cornell box `direct` (tent) −2.2%, veach-plates (box) "
              "−1.6%, veach-plates with `--rfilter gaussian` −0.8%.",
              "- *Tried, not kept (third session):* the estimator cache's search by layout without a slice "
              "`==` (a call into libc's `memcmp` on every estimate: callgrind's simulated instruction-cache "
              "misses of `mis` −35%, but the same instructions ±0.1% and no time change, minima of 9 "
              "alternating 0.233 against 0.235 s; a further change moved the simulated misses by +23%, so "
              "they follow code layout) and the per-technique counts reset without `memset`; 240 more bytes "
              "in each `ocv-carry` pixel pool (`ocv-carry` / `mis` 1.204 → 1.187 in the same run, SPE 1: the "
              "pools' size is not what its overhead there costs, so slimming them was not done).",
              "- *Tried, not kept:* at most 1 or 2 "
              "primitives per BVH leaf instead of 3 (bunny, checkers within 0.03% of the instructions, "
              "Cornell box +5% with 1); the film's variance sums left out (0.7% fewer instructions).", "",
              "What was done on 2026-12-24 (images bit-identical throughout; the tables on this page are "
              "still the 2026-12-18 run, and this session's timings are medians of 5 alternating repeats, "
              "1 thread, on a busy machine):", "",
              "- *Emission-only rays compute only the position and normals of the light point they "
              "reach* (`Geometry::surface_normals`): an area light's radiance is uniform, so a sphere "
              "light's uv (an `atan2` and an `acos`), its derivatives and the shading frame were waste. "
              "`dms` on checkers (SPE 64) 1.15× faster; `direct` unchanged (checkers −0.1% "
              "instructions). Emitters take the shading normal by reference into the hit: by value, the "
              "camera ray's interaction was copied twice more per sample.",
              "- *`dms` sees each light group from its shading point* (`Group::at`): a sphere light's "
              "cone (distance, opening, frame, density) once for all the point's samples instead of per "
              "sample. Render instructions: checkers (SPE 64) −6.3%, room −4.7%. With both changes, "
              "against the binary before them, the built-in Table 1 scenes at their own estimator and "
              "SPE: room 3.88 → 3.10 s (1.25×), checkers 5.30 → 4.38 s (1.21×), buddha 2.86 → 2.35 s "
              "(1.22×); the Cornell box (a mesh light) and `direct` the same within the noise.",
              "- *`ocv-carry` of one regressor in one pass* (`PooledEquations::carry_one`): the pool's "
              "slopes, the estimate and the absorb on the five inline sums, the general calls' "
              "operations in their order (a unit test compares them bit for bit). Render instructions "
              "over `mis`, Cornell box `dms` (64², 4 spp at SPE 1 and 4; 64², 1 spp at SPE 16; 32², 1 spp "
              "at SPE 64): `ocv-carry` 1.086 / 1.042 / 1.027 / 1.018 → 1.064 / 1.034 / 1.025 / 1.018 at SPE "
              "1 / 4 / 16 / 64, `ocv` 1.023 / 1.023 / 1.018 / 1.016. In time (256², 16 spp, 11 alternating "
              "repeats): `ocv-carry` / `mis` 1.104 → 1.089 at SPE 1, 1.057 → 1.038 at SPE 4. What is left "
              "at SPE 1, about 480 instructions an estimate: the pass itself (about 200), the "
              "per-sample sums, the pool swaps and a pool's allocation and release per pixel.",
              "- *Tried, not kept:* a division-free multi-jittered sampler (the permutations' `mod n` by "
              "a multiply-high rotation, a point's row and column in f64, reciprocals per grid): the same "
              "instructions and the same time on checkers (1.751 against 1.760 s, 7 alternating); a "
              "mesh's own emission point without texture coordinates (+0.1–0.2% instructions).", "",
              "What was done on 2026-12-24 (second session; images bit-identical throughout, the tables "
              "on this page still the 2026-12-18 run; render instructions from callgrind, the difference "
              "of two runs of 1 and 3 spp so that loading cancels):", "",
              "- *A BVH of at most 4 primitives is no tree*: each primitive is tested in turn, where "
              "setting up a traversal cost about 400 instructions a ray (the emitters of checkers and "
              "buddha, two sphere lights, and checkers' whole scene). Render instructions: checkers "
              "`dms` −9.6%, buddha −6.5%, built-in Cornell box −5.5%, veach-plates −2.4%, shared Cornell "
              "box `direct` −1.25%. Room's five sphere lights tested in turn took +0.35%, so from 5 "
              "primitives the tree stays.",
              "- *`dms` culls its emission rays at the shading point when every emitter is a sphere* "
              "(`EmittersAt`): each sphere's cone from the point, grown by the spawn offset and by 10⁻⁹, "
              "rules out the directions that surely miss it; the rest are tested exactly as the "
              "emitters' BVH tests them, and the light groups' densities skip the same spheres. On "
              "top of the above: room −8.8%, checkers −3.8%, buddha −3.5%.",
              "- *Together, against the binary before them* (render instructions): `dms` at the scenes' "
              "estimator and SPE, checkers −13.2%, buddha −10.8%, room −9.0%; `direct` checkers −8.9%, "
              "room unchanged. In time (1 thread, medians of 5 alternating repeats, a busy machine): room "
              "3.36 → 3.11 s, checkers (250², 2 spp) 4.88 → 4.06 s, buddha (128×256, 2 spp) 2.63 → 2.14 s.",
              "- *Loading rough plastic:* its interface tables drew their 128 × 128 quadrature normals "
              "again for each of their 128 cosines; drawn from the full distribution they do not "
              "depend on the direction, so one set now serves all (the same tables bit for bit). "
              "Loading room (three rough plastics): 2.31 → 1.43 G instructions, 0.55 → 0.23 s "
              "(medians of 5 alternating, busy host); checkers 766 → 459 M.",
              "- *Tried, not kept:* the estimator's density check without a branch per density (the "
              "compiler had already made it branch-free: the same instructions); the sphere cull in "
              "`direct`, one BSDF ray per point (room +11% render instructions).", "",
              "What was done on 2026-12-24 (third session; images bit-identical, the tables on this "
              "page still the 2026-12-18 run): `ocv-carry`'s overhead over balance MIS at equal samples "
              "(Cornell box, `dms`, render instructions of 8 spp less those of 4, 128² at SPE 1 and 4, "
              "64² at 16 and 64) fell from +6.0%, +3.2%, +2.1%, +1.8% to +4.3%, +2.3%, +1.9%, +1.7% at "
              "SPE 1, 4, 16, 64 (375 → 270 instructions an estimate at SPE 1, 477 → 348 at SPE 4):", "",
              "- *The render loop holds a pixel's state over its samples of a pass* "
              "(`Integrator::pixel_memory`, `li_pixel`) instead of `dms` locking the pixel's mutex per "
              "camera sample: SPE 1 5.60% → 4.52%, SPE 4 2.89% → 2.41%.",
              "- *The pool's swap in and out of the estimator inlined* (a call cost about 18 "
              "instructions a swap, two per estimate): SPE 1 6.01% → 5.60%.",
              "- *A pool stops adding to its one-shared-intercept sums once an estimate has two "
              "samples* (they are only read while none has): SPE 4 3.03% → 2.89%; nothing at SPE 1, "
              "where every estimate has one sample and the slopes come from those sums.",
              "- *`ocv-carry`'s one-regressor estimate in a stack frame of its own*, apart from the "
              "general path's several kilobytes: SPE 1 4.52% → 4.32%.",
              "- What is left at SPE 1 is arithmetic: about 190 instructions an estimate in "
              "`PooledEquations::carry_one` (the slope from the pool, the estimate, the pool's "
              "update) and 46 a sample for the regression sums. In time the host was too noisy to "
              "tell: 11 alternating runs (256², 16 spp) gave SPE 1 +2.4% (median) and +7.2% "
              "(minimum) against +8.8% and +8.1% before.",
              "- *The comparison with Mitsuba 3 at the top of this page was run again* (`--part peers "
              "--repeats 5`; the scaling tables are still the 2026-12-18 run's). The host was busy: "
              "every renderer took 1.1–1.8× its 2026-12-18 times (Cornell box `scalar_rgb` 3.28 → "
              "3.99 s, `llvm_ad_rgb` 1.21 → 1.44 s; bunny-1m `llvm_ad_rgb` 1.34 → 2.34 s), unevenly, so "
              "the ratios moved by more than the code did. Per sample `ocv` is 0.74–1.10× `scalar_rgb` "
              "and 0.24–0.61× `llvm_ad_rgb`; at equal error 0.78–1.93× and 0.39–1.01×. A run an hour "
              "earlier with 3 repeats (`2026-12-24-peers.json`) gave 0.71–1.18×, 0.23–0.55×, "
              "0.81–1.92× and 0.31–0.92×. The `llvm_ad_rgb` target is missed on every scene but one "
              "equal-error cell (bunny-1m, 1 thread, 1.01×, inside the noise). Mitsuba's `llvm_ad_rgb` "
              "needs Debian's `libllvm19` (`apt-get install libllvm19`): with the image's LLVM 15 its "
              "kernels abort (\"Cannot select: fmaximum\"), as `../shared/docs/PEERS.md` says.", "",
              "What was done on 2026-12-24 (fourth session; images bit-identical): `ocv-carry`'s "
              "overhead over balance MIS at equal samples, measured as above with the session's first "
              "binary in the same run, went from +4.23%, +2.30%, +1.86%, +1.72% to **+2.79%, +1.86%, "
              "+1.58%, +1.48%** at SPE 1, 4, 16, 64 (265 → 174 instructions an estimate at SPE 1): "
              "≤ 3% in instructions at every SPE.", "",
              "- *One dispatch per estimate for the pixel's pool* (`Estimator::finish_with_pool`: the "
              "swap in, the estimate and the swap out in one `match`, the pooled `finish` inlined; the "
              "samples never read the pool): 234 → 193 instructions an estimate at SPE 1.",
              "- *An estimate of one sample adds nothing to a pool's centred sums* (`x·x − x·x` is "
              "exactly zero for finite sums): 265 → 234 at SPE 1, where it is every estimate. As "
              "first written LLVM spent the 40 instructions saved elsewhere (a loop no longer "
              "unrolled); the version that borrows the pool's inline sums once kept them.",
              "- *`Σy²` summed only where it is read*: by `ocv-shrink`'s residual variance alone, "
              "so the other pooled estimators' samples and a pool's one-shared-intercept sums skip "
              "it: 193 → 174 at SPE 1, and the most at SPE 16 and 64 (per sample).",
              "- A whole 128², 4 spp render at SPE 1 (loading excluded, the pixels' pool allocation "
              "included, about 127 instructions an estimate there) went +6.3% → +4.8%.",
              "- *The benchmark measures this itself now*: `tools/bench.py --part overhead` (part of a full "
              "run, at SPE 1 in the smoke run; needs valgrind) counts the instructions with callgrind and "
              "writes the table at the end of this page; until now these figures came from scripts "
              "outside the repository.",
              "- *In time the overhead is larger than in instructions*, because the fit is a chain of "
              "divisions and a square root that the render waits on: 11 alternating runs (256², 16 spp, "
              "1 thread, median of the paired ratios) gave `ocv-carry` over `mis` +6.7% at SPE 1 and "
              "+4.4% at SPE 4 for the session's first binary, +6.9% and +3.7% after the steps above "
              "(the same in time at SPE 1). *A one-column system is now solved as `b / m`* (one "
              "division per channel, where the Cholesky steps divided by `√m` twice; the paper's `ocv` "
              "has its own one-regressor fit, changed alike): +7.4% → +5.3% "
              "at SPE 1 and +3.8% → +2.9% at SPE 4 in a second run of 11, for the same instructions "
              "(173 an estimate). The images are the same EXR bytes (the last bits of the f64 slopes "
              "differ; checked on the Cornell box for every pooled estimator, `ocv` at SPE 4 and 64, "
              "`ocv-unbiased`, and on checkers, buddha and room). So in time ≤ 3% is met at SPE 4 and "
              "missed at SPE 1.", "",
              "What was measured on 2026-12-24 (fifth session; no renderer change): *where "
              "`ocv-carry`'s extra time at few samples per pixel goes*. The Cornell box, `dms` at "
              "SPE 1, 256², 1 thread, `mis` against `ocv-carry`: page faults 6250 → 11390 (+5100) "
              "and peak memory 17.2 → 40.7 MiB at 4, 16 and 64 spp alike (the pixels' pools: 240 "
              "bytes each, their malloc headers and the per-pixel states, about 370 bytes a pixel "
              "in all), and kernel time 20–27 → 45–54 ms a render (two rounds of 10 renders each, "
              "`/usr/bin/time`): about 5 µs a fault on this VM, some 10% of a 4 spp render (0.23–"
              "0.3 s here), 1% at 64 spp. So at low spp the overhead in time is fresh memory more "
              "than arithmetic: the paired wall-time ratios of 5 alternating repeats (noisy: the "
              "host varied 2× between repeats) were 1.12, 1.04 and 1.02 at 4, 16 and 64 spp. Fewer "
              "faults need huge pages (the host's transparent huge pages are `madvise` only, and "
              "`madvise` is `unsafe`, which the workspace forbids) or smaller pools; neither is "
              "done.", "",
              "What was done on 2026-12-24 (sixth session; images bit-identical): *`ocv render` "
              "keeps no state per pixel*. Its one pass (`Pass::last`) renders each pixel with a "
              "state of its own: a tile's first pixel a fresh one, each next pixel the one before, "
              "cleared (no allocation per pixel). The plan's per-pixel states are allocated only "
              "when a pixel is first asked for (the evaluation's chains of passes, which carry fits "
              "from pass to pass). Cornell box `dms`, 2 threads: at 256², 4 spp page faults "
              "`ocv-carry` (SPE 1) 11385 → 6221 and peak 41.3 → 18.4 MiB, `ocv-adapt` (SPE 4) "
              "13917 → 5192 and 51.5 → 18.4 MiB, `mis` 6264 and 18.4 MiB; at 1920×1080, 1 spp, "
              "`ocv-carry` 861 → 272 MB and `ocv-adapt` 1182 → 269 MB, `mis` 271 MB. Whole-run "
              "instructions (callgrind, 128², 4 spp, SPE 1, loading included): `ocv-carry` over "
              "`mis` +4.4% → +2.6%, which is what its estimates cost (8 spp less 4): no fixed cost "
              "per pixel is left. In time, 256², 4 spp, SPE 1, 1 thread, 21 alternating rounds of "
              "both binaries, three runs: the fastest renders' ratio went from 1.13–1.18 to "
              "1.045–1.065 (medians of the paired ratios 1.14–1.15 → 1.08 in the two quieter "
              "runs; in the third, identical renders varied 2×). So ≤ 3% in time is still missed "
              "at SPE 1 with few samples. The huge pages of the fifth session's note are not "
              "needed for this. The SPE table above is still the 2026-12-18 run's: this session's "
              "`--part scaling --series spe` run (128², 11 repeats) was noise (`ocv-carry` 0.93× "
              "`mis` at SPE 64).", "",
              "What was done on 2026-12-24 (seventh session; images bit-identical): *`irrcache` "
              "holds the pixel's state as `dms` does*. Its camera samples that miss the cache "
              "(non-diffuse surfaces) shade with `dms`'s estimate, and locked the plan's per-pixel "
              "state at every such sample, so a last pass allocated every pixel's: veach-plates, "
              "768×512, 4 spp, `ocv-carry` SPE 1, 2 threads: peak 170 → 73 MiB and page faults "
              "52.5k → 27.6k (`mis` 73 MiB, 27.6k). *The PNG preview* is written with the `png` "
              "crate's `Fast` deflate: at 1920×1080 (Cornell box, 1 spp) what a render spends "
              "besides rendering (loading and both files) went from 0.74–1.02 s to 0.33–0.35 s "
              "(three runs each), for a PNG 1.24× the bytes with the same pixels. *Tried, not "
              "kept:* the sampler's divisions by its fixed counts replaced by multiplications "
              "(exact, Lemire, Kaser and Kurz 2019's method) with the grid computed once per "
              "pass: `perf annotate` put a fifth of a multi-jittered draw's time on `div`, but "
              "checkers `direct`, 16 spp, 1 thread, took 1.027× (256², 9 alternating rounds), "
              "0.996× and 0.972× (192², 15 rounds each) the time of the binary before (fastest "
              "renders; the same images, 0.4% more instructions): within the noise, not kept.", "",
              "Later that session (images bit-identical): *`dms` with many lights*. A plan's light "
              "groups seen from a shading point keep their sphere lights' cones for up to 64 lights, "
              "whatever the groups' sizes (before, only groups of at most four lights had them, and "
              "only the first 8 groups: with 64 sphere lights in 8 groups, 60% of a render went to "
              "`Scene::emitter_pdf` per sample); rectangle, disk and mesh lights get the cone of a ball "
              "around their bounding box, outside which their density is 0 without a triangle test "
              "(64 small squares: 72% of the render was those tests). Against the binary before this "
              "session, 128², 4 spp, SPE 16, 1 thread, medians of 3 alternating: 64 sphere lights "
              "1.91 → 0.59 s grouped (3.3×) and 1.64 → 1.01 s with one component per light (1.6×); 64 "
              "squares 2.40 → 0.62 s (3.9×) and 2.47 → 0.79 s (3.1×); 8 squares 1.27× and 1.52×; one "
              "light 0.98–1.07× (noise). Render instructions elsewhere (callgrind, 64², 2 spp): the "
              "Cornell boxes' one rectangle light −4.0 to −4.4% (`dms`), checkers +0.4%, room −0.2%, "
              "veach-plates +0.6%. The lights table above is this binary's run (5 repeats; the host "
              "was noisy, one light grouped and alone differ by 5% in the same run), with square "
              "lights added: from 1 to 64 lights `dms` now takes 2.9× the time (sphere lights, "
              "grouped) where the 2026-12-18 run took 4.9×.", "",
              "What was done on 2026-12-25 (eighth session; images bit-identical): *a blend of "
              "weight 0 or 1 evaluates one BSDF*. The paper's checkers floor is a `blendbsdf` of a "
              "diffuse and a rough plastic BSDF under a checkerboard weight of 0 and 1; the blend "
              "evaluated both everywhere and multiplied one by 0. It now evaluates only the one it "
              "weighs (the same numbers: `b · 1 + (+0)`), `dms` resolves it once per shading point "
              "for all its directions (`Bsdf::at_point`), and a blend's sample reads its weight "
              "texture once and, where the weight is 0 or 1, keeps the nested BSDF's sample when "
              "that is its own `eval_pdf` bit for bit (rough plastic and conductor) instead of "
              "evaluating it again. *An area light's sample* computes its point's position and normals "
              "only (a rectangle's uv derivatives took six divisions). Render instructions "
              "(callgrind, 64², 1 thread, loading subtracted), against the binary before: checkers "
              "`direct` 4 spp 119.1 → 105.3 M (−11.6%), `dms` `ocv` SPE 64 887.5 → 697.5 M (−21.4%); "
              "whole runs: shared Cornell box `direct` −1.7%, veach-plates, room and buddha −0.0 to "
              "−0.1%. In time (the binary before this session against the one before the last "
              "change, 256², 1 thread, alternating, fastest renders): checkers `direct` 16 spp "
              "0.847× (9 rounds), `dms` SPE 64 0.837× (7 rounds). Checkers against Mitsuba again (5 repeats, a noisy host: `ocv` took 4.6–6.3 s "
              "at 1 thread across the repeats): 0.79× `scalar_rgb` and 0.28× `llvm_ad_rgb` at 1 "
              "thread, 0.79× and 0.26× at 2 (the table: 0.82×/0.74× and 0.24×), within the "
              "noise, so the table above is not replaced (that run: `docs/bench-data/2026-12-25-checkers.json`). *Tried, not kept:* G1(wo, m) computed "
              "once for a rough BSDF's masking and its visible-normal density (−0.4% of `dms`'s "
              "instructions: the compiler had mostly shared it already); a branchless count for "
              "short CDFs in `sample_discrete` (−0.1% of instructions, and cachegrind's branch "
              "simulation counted 3% more mispredictions on the Cornell box with `path`).", "",
              "What was done on 2026-12-25 (ninth session; the f32 images the same EXR bytes on the "
              "shared Cornell box with `direct`, `path` and `dms`, checkers, veach-plates, room, buddha "
              "and the built-in Cornell box, except where the rectangle light's samples moved): "
              "*`dms`'s BSDF-technique slots take the sample's value and density* (`weight · pdf`, "
              "`pdf`) where the BSDF says its sample is its `eval_pdf` (rough plastic, rough "
              "conductor, blend), instead of evaluating the BSDF again at the direction brought back "
              "through the shading frame: checkers `dms` SPE 64 render instructions 697.3 → 663.1 M "
              "(−4.9%); whole runs veach-plates −0.5%, room −0.4%, buddha −1.8%. *A `rectangle` is "
              "sampled as its parallelogram* (`p0 + u·e1 + v·e2`, as Mitsuba), not by picking one of its "
              "two triangles and warping a square onto it: the Cornell boxes' light samples are other "
              "points of the same distribution (golden hashes re-recorded), and a stratified 2D draw "
              "keeps its strata on the light: the built-in Cornell box, `direct`, 64², 16 spp, 12 seeds "
              "against one reference: relMSE of one render 9.85e-4 → 9.24e-4 (−6%), perceptual error "
              "0.288 → 0.253. *A `rectangle`'s and a `cube`'s faces are shaded as parallelograms*: a "
              "hit's uv read off the face's plane, its normal and derivatives constant, where the "
              "triangle's barycentrics, normal and uv derivatives (six divisions) were computed at "
              "every hit. Render instructions (callgrind, 64², 4 spp, 1 thread, loading subtracted), "
              "the session's first binary against its last: shared Cornell box `direct` 93.74 → 86.64 M "
              "(−7.6%), `path` 301.4 → 274.8 M (−8.8%), checkers `direct` 105.2 → 100.3 M (−4.7%). "
              "In time the host was too noisy to resolve these (Cornell box `direct`, 16 spp, 256², 7 "
              "alternating rounds: one binary's renders ranged 0.90–1.43 s). *Against Mitsuba again* "
              "(5 repeats, the binary before the cubes' change, `docs/bench-data/2026-12-25-peers.json`, "
              "which replaces the table's cbox, checkers and cbox-path rows; Mitsuba's own times there "
              "are within 11% of the table's earlier run, most within 5%): cbox 1.07× → 1.22× `scalar_rgb` at 1 thread "
              "(1.10× → 1.13× at 2) and 0.38× → 0.47× `llvm_ad_rgb` (0.41× → 0.45×); checkers 0.82× → "
              "0.93× (0.74× → 0.97×) and 0.24× → 0.26× (0.24× → 0.27×); cbox-path 0.79× → 0.92× (0.80× → "
              "0.89×) and 0.39× → 0.44× (0.44× → 0.48×), this session's and the eighth's changes together. "
              "The overhead table below is this session's last binary (`docs/bench-data/2026-12-25-overhead.json`): "
              "`mis` itself got cheaper on the Cornell box (SPE 1: 409.4 → 371.9 M, −9.2%) while what "
              "the fit costs did not change, so OCV's share grew, as the issue foresaw: `ocv` +2.40% → "
              "+2.62%, +2.38% → +2.81%, +1.87% → +2.27%, +1.69% → +2.05% and `ocv-carry` +2.77% → "
              "+2.93%, +1.86% → +2.20%, +1.58% → +1.90%, +1.48% → +1.79% at SPE 1, 4, 16, 64: still ≤ 3% "
              "in instructions at every SPE, with `ocv-carry` at SPE 1 the closest.", "",
              "What was done on 2026-12-25 (tenth session; the f32 images the same EXR bytes on the "
              "shared Cornell box with `direct`, `path` and `dms`, checkers, veach-plates, room, buddha "
              "and the built-in Cornell box): *a face of a `rectangle` or `cube` is one BVH primitive* "
              "(the ray meets its plane, then `(u, v)` off the dual basis must lie in `[0, 1]²`; the hit "
              "names the triangle it lies in), where the BVH held its two triangles and tested each. "
              "Render instructions (callgrind, 64², 1 thread, loading subtracted), the session's first "
              "binary against its last: shared Cornell box `direct` (4 spp) 86.64 → 72.83 M (−15.9%), "
              "`path` 274.8 → 222.0 M (−19.2%), checkers `direct` 100.5 → 95.3 M (−5.1%), veach-plates "
              "`dms` 2617.6 → 2429.7 M (−7.2%), room `dms` (1 spp) 253.0 → 245.1 M (−3.1%). *A rough "
              "plastic's tables sum only the part each needs* (the transmittance table transmission, the "
              "internal reflectance reflection; both were summed for each) with the incident "
              "direction's masking computed once per direction: the same tables bit for bit, checkers' "
              "whole load 443.9 → 218.5 M instructions, room's 1427 → 684 M (the load column: checkers "
              "0.05 → 0.02 s, bunny 0.16 → 0.10 s). *A `twosided` BSDF says its sample is its "
              "`eval_pdf` when both its sides do*, so `dms` keeps a two-sided rough BSDF's sample as it "
              "keeps the bare one's (checkers with its floor wrapped in `twosided`, `dms` SPE 64: render "
              "750 → 695 M, −7.3%; no shipped scene wraps a rough BSDF so). *Against Mitsuba again* "
              "(`--part peers --repeats 5`, `docs/bench-data/2026-12-25-peers10.json`, replacing the "
              "table's Cornell box, bunny, veach-plates, checkers and cbox-path rows): cbox 1.22× → "
              "1.29× `scalar_rgb` at 1 thread (1.13× → 1.36× at 2) and 0.47× → 0.51× `llvm_ad_rgb` "
              "(0.45× → 0.49×); cbox-path 0.92× → 1.07× (0.89× → 1.06×) and 0.44× → 0.53× (0.48× → "
              "0.49×); veach-plates 0.96× → 1.14× (0.90× → 0.89×; 0.05–0.1 s renders); checkers 0.93× → "
              "0.97× (0.97× → 0.91×); bunny 0.80× → 0.89× (0.83× → 0.87×), its row last run before the "
              "eighth session; bunny-1m (`2026-12-25-peers10b.json`, half an hour later) 1.00× → 0.84× "
              "(0.76× → 0.90×) and 0.61× → 0.49× (0.45× → 0.49×), its earlier row from the busy host of "
              "2026-12-24, its loading now 1.07 s against `scalar_rgb`'s 1.50 s (was 1.97 s and 1.80 s). The host was quicker than in the ninth session's run (Mitsuba's "
              "`scalar_rgb` 0.87–0.94× its times there at 1 thread), so only the ratios compare. *OCV's "
              "overhead, counted again on the last binary* (`docs/bench-data/2026-12-25-overhead2.json`): "
              "`mis` on the Cornell box 371.9 → 324.8 M at SPE 1 (−12.7%), the fit unchanged, so `ocv` "
              "+2.62% → +2.78%, +2.81% → +3.26%, +2.27% → +2.65%, +2.05% → +2.41% and `ocv-carry` "
              "+2.93% → +3.18%, +2.20% → +2.57%, +1.90% → +2.23%, +1.79% → +2.11% at SPE 1, 4, 16, 64: "
              "**over 3% in two cells** (`ocv-carry` at SPE 1, `ocv` at SPE 4), the target missed there "
              "in instructions too.", "",
              "What was done on 2026-12-25 (eleventh session; every change keeps the images the same "
              "EXR bytes on the eight scene and integrator pairs, and the estimates the same bits): "
              "*`ocv`'s one-regressor estimate in one pass* (`NormalEquations::free_estimate_one`: "
              "`solve`'s free-intercept path, `b_0 + b_1` and the reset, without `solve`'s call and "
              "frame), the held one-sample fit on slices of known length one, and the pooled modes' "
              "tests of their mode folded to constants. *A face's shading frame made once* (a rectangle "
              "or cube face holds `Frame::from_normal_tangent` of its normal and `dp/du`; every hit built "
              "it): Cornell box render instructions `direct` −2.2%, `path` −2.8%, time 0.96× and "
              "0.93–0.95×. *The sampler's divisions by the count and the grid's sides as "
              "multiplications* (Lemire, Kaser and Kurz's exact 32-bit division, the grid and its "
              "divisors made once per tile): bunny 0.990× the time, checkers within the noise. "
              "veach-plates is benchmarked at 384×256 (16× its default pixels: its 96×64 renders took "
              "0.04–0.1 s, too short for a ratio). *Against Mitsuba again* (`--part peers --repeats 5` "
              "on 43da5a2, `docs/bench-data/2026-12-25-peers11.json`, and bunny-1m in "
              "`2026-12-25-peers11b.json` right after; every row replaced): cbox 1.29× → 1.39× "
              "`scalar_rgb` at 1 thread (1.36× → 1.44× at 2), `llvm_ad_rgb` 0.51× (0.49× → 0.51×); "
              "cbox-path 1.07× → 1.10× (1.06× → 1.10×), 0.53× → 0.55× (0.49× → 0.52×); checkers 0.97× → "
              "1.03× (0.91× → 1.00×), 0.28× → 0.31× (0.27× → 0.29×); bunny 0.89× → 0.93× (0.87× → "
              "0.85×), 0.45× → 0.47× (0.42× → 0.41×); bunny-1m 0.84× → 0.85× (0.90× → 0.88×), 0.49× → "
              "0.50× (0.49× → 0.48×); veach-plates, now at 384×256, 1.20× (1.14×) and 0.44× (0.43×). "
              "*OCV's overhead counted again* (`docs/bench-data/2026-12-25-overhead3.json`, on "
              "43da5a2): `mis` 324.8 → 316.3 M at SPE 1 (the face frame), `ocv` +2.78% → +2.28%, "
              "+3.26% → +2.49%, +2.65% → +2.29%, +2.41% → +2.20% and `ocv-carry` +3.18% → +2.90%, "
              "+2.57% → +2.16%, +2.23% → +1.89%, +2.11% → +1.79% at SPE 1, 4, 16, 64: **≤ 3% in every "
              "cell again** (in time, 256², 16 spp, 1 thread, 9 alternating rounds: `ocv-carry` at SPE 1 "
              "1.041 fastest / 1.023 median pair, `ocv` at SPE 4 1.026 / 1.028). *Each tile one rayon "
              "job* (`with_max_len(1)`; rayon splits a range only a few times unless a part is stolen, "
              "so at a band's end one thread could run a part of 32–64 tiles alone while the other "
              "waited): bunny at 2 threads 1.30 → 1.16 s, checkers 0.96×, veach-plates 0.98×, 1 thread "
              "and the Cornell box unchanged. *The table's rerun on that code* (2692b54, "
              "`2026-12-25-peers12.json`, every row but bunny-1m): cbox 1.36× and 1.46× `scalar_rgb`, "
              "bunny 0.92× and 0.96× (0.85× at 2 threads before), checkers 1.03× and 1.01×, cbox-path "
              "1.10× and 1.16×, veach-plates 1.18× and 1.12×; `llvm_ad_rgb` 0.30–0.56×. bunny-1m's "
              "rerun (`2026-12-25-peers12b.json`) met a busier host (Mitsuba's times 1.08–1.24× the run "
              "before; `ocv` 0.87× and 0.80× `scalar_rgb`) and is not shown: the tile change measured "
              "1.004× and 0.994× there (7 alternating rounds, 2 threads).", ""]
    lines += ["", "Scenes:", ""]
    for row in report["results"]:
        extra = f", `{' '.join(row['params'])}`" if row["params"] else ""
        lines.append(f"- `{row['scene']}`: {row['note']}; `{row['integrator']}`{extra}.")
    lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""The speed benchmark: the same Mitsuba 3 XML files rendered by `ocv` and by Mitsuba 3
(`scalar_rgb` and `llvm_ad_rgb`) at equal samples per pixel, at 1 thread and at 2, each
image scored against one high-sample reference so that speed is never bought with a wrong
image. Results go to docs/benchmarks.md (and BENCH_DIR/bench.json).

    .venv-peer/bin/python tools/bench.py                  # everything (about 20-30 min here)
    .venv-peer/bin/python tools/bench.py --scenes cbox --repeats 1
    .venv-peer/bin/python tools/bench.py --smoke          # tiny images, checks the program (CI)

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
        ("veach-plates", os.path.join(builtin, "veach-plates.xml"), {}, "direct", [], 16, None, None,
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

def ocv_render(ocv, scene, defines, integrator, params, spp, width, height, threads, seed, output, extra=()):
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
    cmd += list(extra)
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{r.stderr}")
    load = re.search(r"loaded .* in ([0-9.]+)s:", r.stderr)
    render = re.search(r"; render ([0-9.]+)s,", r.stderr)
    if not (load and render):
        raise RuntimeError(f"could not read the times from ocv's output:\n{r.stderr}")
    return {"load": float(load.group(1)), "render": float(render.group(1))}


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


# ---------------------------------------------------------------- driver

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
    args = ap.parse_args()
    if args.worker:
        return worker(args.worker)
    if args.smoke:
        args.repeats, args.ref_factor, args.doc = 1, 4, "-"
        args.out = os.path.join(REPO, "target", "bench-smoke")
    os.makedirs(os.path.join(args.out, "ref"), exist_ok=True)
    if not args.no_build:
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "ocv-cli"], cwd=REPO, check=True)
    ocv = os.path.join(REPO, "target", "release", "ocv")
    threads = [int(t) for t in args.threads.split(",")]
    variants = [v for v in args.variants.split(",") if v]
    wanted = set(args.scenes.split(",")) if args.scenes else None
    todo = [s for s in scenes(args.out, args.smoke) if wanted is None or s[0] in wanted]
    if wanted and len(todo) != len(wanted):
        known = ", ".join(s[0] for s in scenes(args.out, args.smoke))
        sys.exit(f"unknown scene in --scenes {args.scenes}; the scenes are {known}")

    workers = {v: Worker(v) for v in variants}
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
            ref = os.path.join(args.out, "ref", f"{name}-{spp * args.ref_factor}spp-{width}x{height}.exr")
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
    report = {"date": datetime.date.today().isoformat(), "machine": machine(), "repeats": args.repeats,
              "ref_factor": args.ref_factor, "results": results}
    with open(os.path.join(args.out, "bench.json"), "w") as f:
        json.dump(report, f, indent=1)
    md = markdown(report, variants)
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
        "",
        "| scene | spp | threads | ocv render | " + " | ".join(f"{v} render" for v in variants)
        + " | " + " | ".join(f"ocv speed-up vs {v}" for v in variants)
        + " | ocv load | " + " | ".join(f"{v} load / first" for v in variants)
        + " | relMSE ocv | " + " | ".join(f"relMSE {v}" for v in variants) + " |",
        "|" + "---|" * (6 + 4 * len(variants)),
    ]
    for row in report["results"]:
        for t, runs in row["runs"].items():
            o = med(runs["ocv"], "render")
            cells = [row["scene"], str(row["spp"]), str(t), f"{o:.3f} s"]
            cells += [f"{med(runs[v], 'render'):.3f} s" for v in variants]
            cells += [f"**{med(runs[v], 'render') / o:.2f}×**" for v in variants]
            cells.append(f"{med(runs['ocv'], 'load'):.2f} s")
            cells += [f"{fmt(med(runs[v], 'load'))} / {fmt(med(runs[v], 'first'))}" for v in variants]
            cells.append(f"{runs['ocv'][0]['rel_mse']:.3g}")
            cells += [f"{runs[v][0]['rel_mse']:.3g}" for v in variants]
            lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Scenes:", ""]
    for row in report["results"]:
        extra = f", `{' '.join(row['params'])}`" if row["params"] else ""
        lines.append(f"- `{row['scene']}`: {row['note']}; `{row['integrator']}`{extra}.")
    lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())

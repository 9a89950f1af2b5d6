#!/usr/bin/env python3
"""Public Mitsuba 3 scenes in the wild (issue 15), checked outside CI: for every scene
file under the given folders, does `ocv info` load it (and if not, what is the first
error), and for the ones that load, do `ocv render` and Mitsuba 3 (tools/mitsuba_render.py)
agree on the image mean with `path` at 64x64, 64 spp (K seeds each, the relative
difference and its z-score)? Prints a Markdown table.

    .venv-peer/bin/python tools/wild_scenes.py /path/to/mitsuba-data/docs/scenes ... \
        [--ocv target/release/ocv] [--render] [--seeds 4] [--integrator path]

Scenes come from public repositories (e.g. mitsuba-renderer/mitsuba-data: one
documentation scene per plugin, scenes/cbox); they are not committed here.
"""
import argparse
import glob
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def first_error(text):
    for line in text.splitlines():
        if "error" in line:
            return re.sub(r"^.*?\.xml:\d+:\d+: ", "", line).strip()[:110]
    return text.strip().splitlines()[-1][:110] if text.strip() else "failed"


def mean_of(exr):
    import mitsuba as mi
    import numpy as np
    mi.set_variant("scalar_rgb")
    a = np.array(mi.Bitmap(exr), dtype=np.float64)[..., :3]
    return a.mean(axis=(0, 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folders", nargs="+")
    ap.add_argument("--ocv", default=os.path.join(HERE, "..", "target", "release", "ocv"))
    ap.add_argument("--render", action="store_true", help="also compare image means with Mitsuba 3")
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--integrator", metavar="TYPE",
                    help="replace the scenes' integrator when loading them too (scenes that name "
                         "their own repository's plugin, e.g. Bitterli's in path-guiding repositories)")
    args = ap.parse_args()
    files = []
    for f in args.folders:
        files += sorted(glob.glob(os.path.join(f, "*.xml"))) if os.path.isdir(f) else [f]
    print("| scene | loads | Mitsuba 3 vs ocv (path, 64², image mean) |")
    print("|---|---|---|")
    loaded = 0
    for f in files:
        info = [args.ocv, "info", f] + (["--integrator", args.integrator] if args.integrator else [])
        r = subprocess.run(info, capture_output=True, text=True, timeout=120)
        name = os.path.relpath(f)
        if r.returncode != 0:
            print(f"| {name} | no: {first_error(r.stderr)} | |")
            continue
        loaded += 1
        agree = ""
        if args.render:
            import numpy as np
            tmp = tempfile.mkdtemp()
            ours, theirs = [], []
            try:
                # `path` for both; a scene whose integrator or sensor sits in an included
                # fragment (which mitsuba_render.py cannot edit) keeps its own settings.
                # The first of these settings Mitsuba accepts (it refuses -D parameters a
                # scene does not declare), probed at 1 spp where the override allows it.
                candidates = [
                    ["--integrator", "path", "--spp", "64", "--width", "64", "--height", "64"],
                    ["-D", "spp=64", "-D", "res=64"],
                    ["-D", "spp=64"],
                ]
                probes = [["--integrator", "path", "--spp", "1", "--width", "8", "--height", "8"],
                          ["-D", "spp=1", "-D", "res=8"], ["-D", "spp=1"]]
                override = []
                for cand, probe_args in zip(candidates, probes):
                    probe = subprocess.run([sys.executable, os.path.join(HERE, "mitsuba_render.py"), f,
                                            "-o", os.path.join(tmp, "probe.exr"), *probe_args],
                                           capture_output=True, timeout=900)
                    if probe.returncode == 0:
                        override = cand
                        break
                for s in range(args.seeds):
                    o = os.path.join(tmp, f"ocv{s}.exr")
                    subprocess.run([args.ocv, "render", f, *override, "--seed", str(s), "-q",
                                    "-o", o], check=True, capture_output=True, timeout=900)
                    m = os.path.join(tmp, "mi.exr")
                    subprocess.run([sys.executable, os.path.join(HERE, "mitsuba_render.py"), f,
                                    "-o", m, *override, "--seeds", str(s)], check=True,
                                   capture_output=True, timeout=900)
                    ours.append(mean_of(o))
                    theirs.append(mean_of(m if os.path.exists(m) else m.replace(".exr", f"_{s}.exr")))
                a, b = np.array(ours).mean(axis=1), np.array(theirs).mean(axis=1)
                se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
                d = a.mean() - b.mean()
                agree = f"{d / b.mean():+.2%} (z {d / se if se > 0 else 0:+.1f})"
            except Exception as e:  # a render failing is a result too
                agree = f"render failed: {str(e)[:80]}"
        print(f"| {name} | yes | {agree} |")
    print(f"\n{loaded} of {len(files)} load.")


if __name__ == "__main__":
    main()

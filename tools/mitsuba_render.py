#!/usr/bin/env python3
"""Render a Mitsuba 3 scene with Mitsuba 3 itself (the peer), for cross-checks.

Like `ocv render`, the scene's integrator can be replaced (public scenes often name one
Mitsuba lacks) and -D parameters, spp, resolution and seed overridden. Several seeds can
be rendered in one call (--seeds 0,1,2) into OUT_<seed>.exr, so that per-pixel means and
variances can be compared with ocv's.

    tools/mitsuba_render.py SCENE.xml -o out.exr --integrator direct --param emitter_samples=1 \
        --spp 16 --width 128 --height 128 --seeds 0,1,2,3
"""
import argparse
import os
import sys
import tempfile
import xml.etree.ElementTree as ET


def prepared_scene(scene, integrator=None, params=(), spp=None, width=None, height=None, moments=False,
                   box_filter=False):
    """Writes a copy of `scene` with its integrator replaced (`integrator` with `params`, a
    list of NAME=VALUE), its film and sampler overridden, and (`moments`) wrapped in
    Mitsuba's moment integrator with a box filter; returns the temporary file's path (the
    caller deletes it). Relative paths of the scene resolve once its folder is on
    Mitsuba's file resolver."""
    tree = ET.parse(scene)
    root = tree.getroot()
    if integrator:
        for old in root.findall("integrator"):
            root.remove(old)
        integ = ET.Element("integrator", {"type": integrator})
        for p in params:
            k, v = p.split("=", 1)
            tag = "boolean" if v in ("true", "false") else ("integer" if v.lstrip("-").isdigit() else "float")
            ET.SubElement(integ, tag, {"name": k, "value": v})
        root.insert(0, integ)
    if moments:
        integ = root.find("integrator")
        if integ is None:
            integ = ET.Element("integrator", {"type": "direct"})
        else:
            root.remove(integ)
        moment = ET.Element("integrator", {"type": "moment"})
        moment.append(integ)
        root.insert(0, moment)
    sensor = root.find("sensor")
    film = sensor.find("film") if sensor is not None else None
    sampler = sensor.find("sampler") if sensor is not None else None

    # Scenes of Mitsuba 0.x name properties in camelCase (Mitsuba 3 upgrades them), so an
    # override must replace e.g. sampleCount rather than add a second sample_count.
    legacy = root.get("version", "3").split(".")[0] in ("0", "1")

    def camel(name):
        head, *rest = name.split("_")
        return head + "".join(w.capitalize() for w in rest)

    def set_prop(parent, tag, name, value):
        for e in parent.findall(tag):
            if e.get("name") == name or (legacy and e.get("name") == camel(name)):
                e.set("value", str(value))
                return
        ET.SubElement(parent, tag, {"name": name, "value": str(value)})

    if film is not None:
        if moments or box_filter:
            for old in film.findall("rfilter"):
                film.remove(old)
            ET.SubElement(film, "rfilter", {"type": "box"})
        if width:
            set_prop(film, "integer", "width", width)
        if height:
            set_prop(film, "integer", "height", height)
    if sampler is not None and spp:
        set_prop(sampler, "integer", "sample_count", spp)
    with tempfile.NamedTemporaryFile("w", suffix=".xml", delete=False) as f:
        tree.write(f, encoding="unicode")
        return f.name


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("-D", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--integrator")
    ap.add_argument("--param", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--spp", type=int)
    ap.add_argument("--width", type=int)
    ap.add_argument("--height", type=int)
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--variant", default="scalar_rgb")
    ap.add_argument("--box-filter", action="store_true",
                    help="replace the film's reconstruction filter with a box (as ocv's --rfilter box)")
    ap.add_argument("--moments", action="store_true",
                    help="box filter, and also write OUT_variance.exr: the per-pixel variance of the "
                         "pixel value, from Mitsuba's moment integrator")
    args = ap.parse_args()

    import mitsuba as mi
    mi.set_variant(args.variant)

    tmp = prepared_scene(args.scene, integrator=args.integrator, params=args.param, spp=args.spp,
                         width=args.width, height=args.height, moments=args.moments,
                         box_filter=args.box_filter)
    params = dict(d.split("=", 1) for d in args.D)
    mi.file_resolver().append(os.path.dirname(os.path.abspath(args.scene)))
    try:
        scene = mi.load_file(tmp, **params)
    finally:
        os.unlink(tmp)
    seeds = [int(s) for s in args.seeds.split(",")]
    base, ext = os.path.splitext(args.output)
    spp = scene.sensors()[0].sampler().sample_count()
    for seed in seeds:
        img = mi.render(scene, seed=seed)
        out = args.output if len(seeds) == 1 else f"{base}_{seed}{ext}"
        if args.moments:
            import numpy as np
            layers = dict(scene.sensors()[0].film().bitmap().split())
            m2_name = next(n for n in layers if n.startswith("m2_"))
            m1 = np.array(layers[m2_name[3:]], dtype=np.float64)
            m2 = np.array(layers[m2_name], dtype=np.float64)
            var = np.maximum(m2 - m1 * m1, 0.0) / max(spp - 1, 1)
            mi.Bitmap(m1.astype(np.float32)).write(out)
            vout = os.path.splitext(out)[0] + "_variance" + ext
            mi.Bitmap(var.astype(np.float32)).write(vout)
            print(vout)
        else:
            mi.Bitmap(img).write(out)
        print(out)


if __name__ == "__main__":
    sys.exit(main())

"""Writes crates/ocv-render/src/spectrum/cie.rs: the CIE 1931 2-degree colour matching
functions and the CIE D65 illuminant (normalised to unit luminance) at 5 nm from 360 to
830 nm, the tables Mitsuba 3 pre-integrates wavelength:value spectra against in its RGB
variants. Values read from the peer (CIE standard data). Run with the peer's Python:
.venv-peer/bin/python tools/gen_cie.py"""
import os

import mitsuba as mi

mi.set_variant("scalar_rgb")
out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "crates", "ocv-render", "src",
                   "spectrum", "cie.rs")
rows = []
for i in range(95):
    w = 360.0 + 5.0 * i
    x, y, z = mi.cie1931_xyz(w)
    rows.append(f"    [{x:.9e}, {y:.9e}, {z:.9e}, {mi.cie_d65(w):.9e}],")
with open(out, "w") as f:
    f.write("//! CIE 1931 2° colour matching functions (x̄, ȳ, z̄) and the D65 illuminant normalised\n"
            "//! to unit luminance, at 5 nm from 360 to 830 nm (CIE standard data; written by\n"
            "//! `tools/gen_cie.py`).\n\n"
            "/// `[x̄, ȳ, z̄, D65]` at `360 + 5 i` nm.\n"
            "#[rustfmt::skip]\n"
            "pub const TABLE: [[f64; 4]; 95] = [\n" + "\n".join(rows) + "\n];\n")
print("wrote", os.path.abspath(out))

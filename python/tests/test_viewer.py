"""The report's interactive viewer (viewer.html) in headless Chromium, driven by Playwright
with real key presses, wheel and mouse moves. Each check reads what the page shows:
- the flipped image;
- the zoom;
- the pixel readout, against the EXR the report wrote;
- exposure, false colour and the colour bars.

Needs Playwright (PyPI) and Debian's `chromium`; without them the tests are skipped,
unless OCV_REQUIRE_CHROMIUM=1 (CI) makes that a failure."""

import os
import shutil
import subprocess
import tempfile

import numpy as np
import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def browser_or_skip():
    required = bool(os.environ.get("OCV_REQUIRE_CHROMIUM"))
    try:
        from playwright.sync_api import sync_playwright  # noqa: F401
    except ImportError:
        if required:
            raise
        pytest.skip("no playwright (pip install playwright)")
    exe = os.environ.get("OCV_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        if required:
            pytest.fail("OCV_REQUIRE_CHROMIUM is set but there is no chromium")
        pytest.skip("no chromium")
    return exe


@pytest.fixture(scope="module")
def report():
    exe = os.environ.get("OCV_BIN", os.path.join(REPO, "target", "release", "ocv"))
    if not os.path.exists(exe):
        pytest.skip(f"no ocv binary at {exe}")
    d = tempfile.mkdtemp(prefix="ocv-viewer-")
    subprocess.run([exe, "compare", os.path.join(REPO, "scenes", "builtin", "cbox.xml"),
                    "--methods", "mis,ocv", "--spp", "4", "--width", "48", "--height", "36",
                    "--ref-spp", "64", "--mode", "samples", "--out", os.path.join(d, "rep"),
                    "--cache", os.path.join(d, "cache"), "-q"], check=True, capture_output=True)
    yield os.path.join(d, "rep")
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="module")
def browser():
    exe = browser_or_skip()
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=["--no-sandbox", "--disable-gpu"])
        yield b
        b.close()


def open_page(browser, path, viewport):
    """A new page showing the viewer at `path`, once its data is drawn; its script errors
    are collected in `.errors`."""
    pg = browser.new_page(viewport=viewport)
    errors = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.goto("file://" + path)
    pg.wait_for_selector("body[data-ready='1']", timeout=20000)
    pg.errors = errors
    return pg


@pytest.fixture(scope="module")
def page(browser, report):
    return open_page(browser, os.path.join(report, "viewer.html"), {"width": 1200, "height": 800})


def canvas(pg):
    """The view's pixels, summarised in the page: (mean of RGB, a checksum)."""
    return tuple(pg.evaluate("""() => { const c = document.getElementById('view');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let sum = 0, h = 0;
        for (let i = 0; i < d.length; i++) { if ((i & 3) !== 3) sum += d[i]; h = (h * 31 + d[i]) | 0; }
        return [sum / (d.length * 0.75), h]; }"""))


def canvas_pixel(pg, x, y):
    """The view's RGB at canvas position (x, y)."""
    return tuple(pg.evaluate(f"""() => Array.from(document.getElementById('view')
        .getContext('2d').getImageData({x}, {y}, 1, 1).data.slice(0, 3))"""))


def test_number_keys_flip_between_reference_and_methods(page):
    page.keyboard.press("c")
    page.keyboard.press("1")
    assert page.get_attribute("body", "data-image") == "0"
    assert "reference" in page.inner_text("#current")
    ref = canvas(page)
    page.keyboard.press("2")
    assert page.get_attribute("body", "data-image") == "1"
    assert "mis" in page.inner_text("#current")
    mis = canvas(page)
    assert ref[1] != mis[1], "the shown image did not change"
    page.keyboard.press("3")
    assert "ocv" in page.inner_text("#current")
    page.keyboard.press("9")  # there is no ninth image: nothing changes
    assert page.get_attribute("body", "data-image") == "2"
    assert not page.errors, page.errors


def exr(path):
    mi = pytest.importorskip("mitsuba")
    mi.set_variant("scalar_rgb")
    return np.array(mi.Bitmap(path), dtype=np.float64)[:, :, :3]


def test_zoom_is_pixel_exact_and_the_readout_shows_the_hdr_value(page, report):
    page.keyboard.press("2")
    page.keyboard.press("0")
    z0 = float(page.get_attribute("body", "data-zoom"))
    box = page.locator("#wrap").bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.wheel(0, -100)
    page.wait_for_function(f"document.body.getAttribute('data-zoom') == '{2 * z0:g}'")
    mis = exr(os.path.join(report, "cbox", "mis.exr"))
    for x, y in [(10, 12), (11, 12), (30, 20)]:
        px, py = page.evaluate(f"ocvViewer.pageXY({x}, {y})")
        page.mouse.move(px, py)
        assert page.get_attribute("#readout", "data-pixel") == f"{x},{y}"
        shown = [float(v) for v in page.get_attribute("#readout", "data-value").split(",")]
        # Half floats: 11 significant bits.
        assert np.allclose(shown, mis[y, x], rtol=1e-3, atol=1e-6), (shown, mis[y, x])
        assert "reference" in page.inner_text("#readout")
    # One screen pixel short of the next image pixel is still this one.
    zoom = 2 * z0
    px, py = page.evaluate("ocvViewer.pageXY(30, 20)")
    page.mouse.move(px + zoom / 2 - 1, py)
    assert page.get_attribute("#readout", "data-pixel") == "30,20"
    page.mouse.move(px + zoom / 2 + 1, py)
    assert page.get_attribute("#readout", "data-pixel") == "31,20"


def test_exposure_false_colour_and_error_maps(page):
    page.keyboard.press("1")
    page.keyboard.press("c")
    page.keyboard.press("0")
    assert not page.is_visible("#colorbar")
    dark = canvas(page)[0]
    page.keyboard.press("e")
    page.keyboard.press("e")
    assert page.get_attribute("body", "data-exposure") == "1"
    bright = canvas(page)[0]
    assert bright > dark * 1.1, (dark, bright)
    page.keyboard.press("f")
    assert page.get_attribute("body", "data-mode") == "false"
    assert page.is_visible("#colorbar") and "luminance" in page.inner_text("#cb-title")
    assert float(page.inner_text("#cb-max")) > float(page.inner_text("#cb-min")) > 0
    page.keyboard.press("2")
    page.keyboard.press("x")
    assert "relative error" in page.inner_text("#cb-title")
    assert float(page.inner_text("#cb-max")) > 0
    # The reference's own error map is all zero: the bottom colour of the bar everywhere.
    page.keyboard.press("1")
    b = page.evaluate("ocvViewer.pageXY(0, 0)")
    wrap = page.locator("#view").bounding_box()
    assert canvas_pixel(page, int(b[0] - wrap["x"]), int(b[1] - wrap["y"])) == (68, 1, 84)
    page.keyboard.press("E")
    page.keyboard.press("E")


def test_the_page_names_its_command_version_and_errors(page):
    meta = page.inner_text("#meta")
    assert "compare" in meta and "ocv 0." in meta and "render times" in meta
    table = page.inner_text("#tables")
    for label in ("mis", "ocv", "direct"):
        assert label in table
    assert "Error / plain" in table.replace("\n", " ")


def test_a_viewer_of_arrays_flips_between_them(browser):
    """ocv.viewer (the worked example's last step) on arrays: the page flips between the
    reference and each labelled image, and its readout shows the array's values."""
    import ocv

    rng = np.random.default_rng(1)
    ref = np.full((12, 16, 3), 0.5)
    ref[:, 8:] = 2.0
    renders = [ref * (1 + 0.1 * rng.standard_normal(ref.shape)) for _ in range(8)]
    brighter = ref * 1.5
    with tempfile.TemporaryDirectory() as d:
        path = ocv.viewer(os.path.join(d, "v.html"), ref,
                          {"noisy": renders, "brighter": brighter}, title="arrays")
        pg = open_page(browser, path, {"width": 1000, "height": 700})
        shown = []
        for key, label in [("1", "reference"), ("2", "noisy"), ("3", "brighter")]:
            pg.keyboard.press(key)
            assert label in pg.inner_text("#current")
            shown.append(canvas(pg))
        assert len({h for _, h in shown}) == 3, "flipping did not change the image"
        assert shown[2][0] > shown[0][0]  # the brighter image is brighter
        px, py = pg.evaluate("ocvViewer.pageXY(12, 3)")
        pg.mouse.move(px, py)
        value = [float(v) for v in pg.get_attribute("#readout", "data-value").split(",")]
        assert np.allclose(value, brighter[3, 12], rtol=1e-3), value
        assert "brighter" in pg.inner_text("body") and "arrays" in pg.inner_text("body")
        assert not pg.errors, pg.errors
        pg.close()

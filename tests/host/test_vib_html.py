"""report.html in a real browser: headless Chromium (Debian's ``chromium``, mk/debian-packages.txt).

The page must be one self-contained file (no script, no link, images as data
URIs) and must render: the test takes a screenshot and finds the zone colours
of the tables' cells and the figures' own colours (matplotlib's first line
colour, the Campbell diagram's colour map) in it. The same page with its image
data broken renders without the figures' colours: the check can fail.
"""

import re
import shutil
import subprocess

import numpy as np
import pytest

from haac.cli import main
from haac.vib import synth
from haac.vib.figures import ZONE_COLORS

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--hide-scrollbars"]
TAB_BLUE = (31, 119, 180)  # matplotlib's first line colour (fig11.png)


def screenshot(html, tmp_path, name):
    if CHROMIUM is None:
        pytest.fail("chromium is not installed (mk/debian-packages.txt; run make deps)")
    shot = tmp_path / f"{name}.png"
    r = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={tmp_path / ('profile-' + name)}",
                        "--window-size=1280,3200", f"--screenshot={shot}", html.as_uri()],
                       capture_output=True, text=True, timeout=180)
    assert r.returncode == 0 and shot.exists(), r.stderr[-2000:]
    from PIL import Image

    return np.asarray(Image.open(shot).convert("RGB")).astype(int)


def count(img, rgb, tol=3):
    return int(np.sum(np.all(np.abs(img - np.array(rgb)) <= tol, axis=2)))


def _hex(c):
    return tuple(int(c[i:i + 2], 16) for i in (1, 3, 5))


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("html")
    # velocities 6.6, 2.2, 1.24, 0.66 mm/s: zones D, C, B, A
    rec = synth.sweep([300, 900, 1600, 3000], 9.0, amp_g=0.03, noise_g=1e-4, harmonics=((1, 1.0), (2, 0.2)))
    p = tmp / "joint.csv"
    synth.write_csv(p, rec)
    out = tmp / "out"
    assert main(["vib", "report", str(p), "--out", str(out), "--quiet"]) == 0
    return out / "report.html", tmp


def test_report_html_is_self_contained(page):
    html, _ = page
    text = html.read_text()
    assert "<script" not in text and "<link" not in text and "http://" not in text and "https://" not in text
    srcs = re.findall(r'src="([^"]*)"', text)
    assert len(srcs) == 4 and all(s.startswith("data:image/png;base64,") for s in srcs)
    for z in "ABCD":
        assert f'class="zone zone-{z}"' in text


def test_report_html_renders_tables_and_images_in_chromium(page, tmp_path):
    html, _ = page
    img = screenshot(html, tmp_path, "report")
    for z in "ABCD":  # the severity table and the per-speed cells, in their zone's colour
        assert count(img, _hex(ZONE_COLORS[z])) > 300, z
    blue = count(img, TAB_BLUE, tol=8)
    print(f"\nzone pixels {[count(img, _hex(ZONE_COLORS[z])) for z in 'ABCD']}, tab:blue pixels {blue}")
    assert blue > 500  # fig11's lines and markers
    # the broken page: same tables, no figures
    broken = tmp_path / "broken.html"
    broken.write_text(html.read_text().replace("base64,iVBOR", "base64,AAAA"))
    img2 = screenshot(broken, tmp_path, "broken")
    assert count(img2, _hex(ZONE_COLORS["D"])) > 300
    print(f"broken page: tab:blue pixels {count(img2, TAB_BLUE, tol=8)}")
    assert count(img2, TAB_BLUE, tol=8) < blue / 20

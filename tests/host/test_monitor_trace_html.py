"""trace.html of `haac scope`: one self-contained page (data and plotter inside), in headless chromium.

A trace made here (a sine on one channel, min/max bins on another, the trigger in the middle)
is rendered; chromium runs the page's script (--dump-dom shows what it drew) and a screenshot
shows the lines in the plotter's first colour and the trigger's dashed red line. The same page
with its data broken draws nothing. `haac scope --sil` writes the page next to its other files.
"""

import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from haac.cli import main
from haac.drive.trace import Trace
from haac.drive import trace_html as html

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--hide-scrollbars",
         "--host-resolver-rules=MAP * ~NOTFOUND", "--window-size=1200,900"]
BLUE, RED = (31, 119, 180), (221, 0, 0)  # plot.js's first series colour, the trigger mark


def chromium(page, tmp_path, *args):
    if CHROMIUM is None:
        pytest.fail("chromium is not installed (mk/debian-packages.txt; run make deps)")
    r = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}", *args, page.as_uri()],
                       capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


def count(img, rgb, tol=10):
    return int(np.sum(np.all(np.abs(img - np.array(rgb)) <= tol, axis=2)))


def make_trace():
    n = 400
    t = (np.arange(n) - 200) * 1.25e-3
    s1 = np.sin(2 * np.pi * 4 * t)
    vals = np.column_stack([s1, s1 - 0.1, s1 + 0.1])
    return Trace(columns=["S1", "Tau1.min", "Tau1.max"], values=vals, raw=np.zeros_like(vals, dtype=np.uint32),
                 trigger_index=200, t_s=t, header={"decimation": 1, "post_mortem": False, "period_us": 1250})


def test_trace_html_is_self_contained_and_draws(tmp_path):
    page = tmp_path / "trace.html"
    page.write_text(html.render(make_trace()), encoding="utf-8")
    text = page.read_text()
    assert "http://" not in text and "https://" not in text and "<link" not in text
    assert not re.search(r"<script[^>]+src=", text)
    assert "default-src 'none'" in text  # the page may load nothing
    dom = chromium(page, tmp_path, "--dump-dom")
    drawn = json.loads(re.search(r'data-drawn="([^"]*)"', dom).group(1).replace("&quot;", '"'))
    assert drawn == {"S1": {"series": 1, "points": 400}, "Tau1": {"series": 2, "points": 800}}
    shot = tmp_path / "trace.png"
    chromium(page, tmp_path, f"--screenshot={shot}")
    from PIL import Image

    img = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    blue, red = count(img, BLUE), count(img, RED, tol=30)
    print(f"\ntrace.html screenshot: {blue} line pixels, {red} trigger-mark pixels")
    assert blue > 1000 and red > 100
    # the trigger mark in the middle of the charts (t = 0 of -0.25..0.25 s)
    cols = np.flatnonzero(np.all(np.abs(img - np.array(RED)) <= 30, axis=2).any(axis=0))
    assert 0.45 < np.median(cols) / img.shape[1] < 0.6
    broken = tmp_path / "broken.html"
    broken.write_text(text.replace('"values":[[', '"values":[[[', 1), encoding="utf-8")
    chromium(broken, tmp_path, f"--screenshot={shot}")
    img = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    assert count(img, BLUE) < blue / 20


def test_haac_scope_writes_trace_html(tmp_path):
    out = tmp_path / "scope"
    assert main(["scope", "--sil", "--channels", "k,S1", "--out", str(out), "--no-plot"]) == 0
    text = (out / "trace.html").read_text()
    doc = json.loads(re.search(r'id="trace-data">(.*?)</script>', text, re.S).group(1))
    assert doc["columns"] == ["k", "S1"] and len(doc["t_s"]) == len(doc["values"][0]) > 100
    k = doc["values"][0]
    assert all(b - a == 1 for a, b in zip(k, k[1:]))
    assert not (out / "trace.png").exists()

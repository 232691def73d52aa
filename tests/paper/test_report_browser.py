"""report.html in a real browser: Debian's headless chromium loads it with no console error,
every ``<img>`` renders (naturalWidth > 0) and a screenshot is not blank.

How the page's state gets out of chromium with no new Python dependency: a test copy of the
page gets a small script first in ``<head>`` (before the page's Content-Security-Policy,
which would refuse a later one) that records ``error`` events (a broken image fires one)
and CSP violations, and on ``load`` writes every image's naturalWidth/Height and those
errors as JSON into a ``<pre>``; ``chromium --headless --dump-dom`` prints the DOM after
load.  ``--enable-logging=stderr`` prints every console message as ``INFO:CONSOLE``; the
report has no script, so any such line is an error (a refused resource, a parse error).

chromium missing is a failure, not a skip: ``.ci/run`` installs it.  On a developer machine
without apt, ``NETSIM_SKIP_BROWSER=1`` skips these tests (said in README.md);
``NETSIM_CHROMIUM=/path/to/chromium`` names another binary.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

PROBE = """<script>
window.__netsimErrors = [];
window.addEventListener("error", function (e) {
  var what = e.message || (e.target && e.target.outerHTML || "").slice(0, 120);
  window.__netsimErrors.push("error: " + what);
}, true);
document.addEventListener("securitypolicyviolation", function (e) {
  window.__netsimErrors.push("refused by the page's policy: " + e.violatedDirective + " "
                             + e.blockedURI);
});
window.addEventListener("load", function () {
  var images = Array.from(document.images, function (i) {
    return {alt: i.alt, complete: i.complete, width: i.naturalWidth, height: i.naturalHeight};
  });
  var pre = document.createElement("pre");
  pre.id = "netsim-browser-test";
  pre.textContent = JSON.stringify({images: images, errors: window.__netsimErrors});
  document.body.appendChild(pre);
});
</script>"""


NUMBERS = (4, 6, 7, 8, 9, 10, 11, 12)  # the figures of report.md, in order


def chromium() -> str:
    """The chromium binary; a failure (not a skip) when there is none."""
    if os.environ.get("NETSIM_SKIP_BROWSER") == "1":
        pytest.skip("NETSIM_SKIP_BROWSER=1: the browser test of report.html is skipped")
    named = os.environ.get("NETSIM_CHROMIUM")
    found = shutil.which(named) if named else (shutil.which("chromium")
                                                or shutil.which("chromium-browser"))
    if not found:
        pytest.fail(f"no chromium{f' at NETSIM_CHROMIUM={named}' if named else ''}: install "
                    "Debian's (apt-get install chromium; .ci/run does), or set "
                    "NETSIM_SKIP_BROWSER=1 on a machine without apt")
    return found


def _chromium(args: list[str], profile: Path) -> subprocess.CompletedProcess:
    command = [chromium(), "--headless=new", "--disable-gpu", "--no-sandbox",
               "--no-first-run", "--hide-scrollbars", f"--user-data-dir={profile}",
               # No connections of chromium's own: a closed network (CI) refuses them, and
               # the refusals must not be mistaken for the page's errors.
               "--disable-background-networking", "--disable-component-update",
               "--disable-sync", "--disable-quic",
               "--enable-logging=stderr", "--v=0", "--virtual-time-budget=5000", *args]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc


def browse(page: Path, tmp: Path) -> dict:
    """Load a test copy of ``page`` in headless chromium: {images, errors, console}."""
    text = page.read_text(encoding="utf-8")
    assert text.count("<head>") == 1
    probe = tmp / f"probe-{page.name}"
    probe.write_text(text.replace("<head>", "<head>" + PROBE, 1), encoding="utf-8")
    proc = _chromium(["--dump-dom", probe.as_uri()], tmp / "profile")
    m = re.search(r'<pre id="netsim-browser-test">(.*?)</pre>', proc.stdout, re.S)
    assert m, "the page never fired load (no probe output): " + proc.stderr[-2000:]
    state = json.loads(html.unescape(m.group(1)))
    state["console"] = [line for line in proc.stderr.splitlines() if ":CONSOLE" in line]
    return state


def problems(state: dict) -> list[str]:
    """Everything wrong with a loaded page, one line each (empty: it is fine)."""
    wrong = [f"console: {line}" for line in state["console"]]
    wrong += state["errors"]
    wrong += [f"image not rendered: {img['alt'][:60]}" for img in state["images"]
              if not img["complete"] or img["width"] <= 0 or img["height"] <= 0]
    return wrong


def screenshot(page: Path, tmp: Path) -> np.ndarray:
    """A 1280 x 2400 screenshot of ``page`` as an RGB float array."""
    import matplotlib.image

    shot = tmp / f"{page.stem}.png"
    _chromium(["--window-size=1280,2400", f"--screenshot={shot}", page.as_uri()],
              tmp / "profile")
    return matplotlib.image.imread(shot)[..., :3]


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    """``report.html`` of a short reproduction (three frames each): the same page as the
    full one, with the same eight figures (Figure 4 from the FOE network)."""
    from netsim.paper import run_rigid
    from netsim.paper.figures import write_figures
    from netsim.paper.foe import run_foe
    from netsim.paper.html import write_html
    from netsim.paper.report import write_report

    out = tmp_path_factory.mktemp("report")
    runs = {n: run_rigid(f"configs/{n}.yaml", ["stimulus.n_frames=3"])
            for n in ("experiment1", "experiment2")}
    foe = run_foe("configs/foe_points.yaml")
    figures = write_figures(runs, out, foe=foe)
    write_report(runs, figures, out, foe=foe)
    return write_html({**runs, foe.name: foe}, figures, out)


def test_the_report_loads_with_every_image_rendered(report, tmp_path):
    state = browse(report, tmp_path)
    assert problems(state) == []
    assert len(state["images"]) == 8
    # Each image is drawn at its PNG's own size: the figures as written.
    import matplotlib.image

    for img, n in zip(state["images"], NUMBERS):
        h, w = matplotlib.image.imread(report.parent / f"figure{n}.png").shape[:2]
        assert (img["width"], img["height"]) == (w, h), n


def test_the_screenshot_is_not_blank(report, tmp_path):
    shot = screenshot(report, tmp_path)
    assert shot.shape[:2] == (2400, 1280)
    ink = (shot < 0.9).any(axis=-1)  # not the white page
    assert 0.03 < ink.mean() < 0.9, ink.mean()
    # Text at the top, tables and figures further down: ink in every quarter.
    assert all(q.mean() > 0.01 for q in np.array_split(ink, 4, axis=0))


def test_a_corrupt_image_is_detected(report, tmp_path):
    text = report.read_text(encoding="utf-8")
    start = text.index("data:image/png;base64,") + len("data:image/png;base64,")
    bad = tmp_path / "corrupt.html"
    bad.write_text(text[:start] + "AAAA" + text[start + 4:], encoding="utf-8")  # not a PNG
    found = problems(browse(bad, tmp_path))
    assert any(p.startswith("image not rendered: Figure 4:") for p in found), found
    assert sum(p.startswith("image not rendered") for p in found) == 1, found


def test_an_external_resource_is_refused_and_reported(report, tmp_path):
    text = report.read_text(encoding="utf-8")
    ext = tmp_path / "external.html"
    ext.write_text(text.replace("<body>", '<body><img alt="remote" '
                                'src="https://example.invalid/x.png">', 1), encoding="utf-8")
    found = problems(browse(ext, tmp_path))
    assert any(p.startswith("console:") and "Content Security Policy" in p for p in found)
    assert "image not rendered: remote" in found


def test_the_page_is_self_contained_and_ordered(report):
    from netsim.paper.report import CAPTIONS

    text = report.read_text(encoding="utf-8")
    # Nothing fetched: every src and href is a data URI or an anchor; no script, no link.
    refs = re.findall(r'(?:src|href)="([^"]*)"', text)
    assert refs and all(r.startswith("data:") or r.startswith("#") for r in refs), refs
    assert "<script" not in text and "<link" not in text and "@import" not in text
    assert "url(" not in text.split("<body>")[0]
    # The summary tables come first, then every figure with its caption and its config.
    assert text.index("<table>") < text.index("<figure>")
    assert text.count("<table>") == 2
    captions = re.findall(r"<figcaption>(.*?)</figcaption>", text)
    assert captions == [html.escape(CAPTIONS[n], quote=False) for n in NUMBERS]
    figures = re.findall(r"<figure>.*?</figure>", text, re.S)
    for n, fig in zip(NUMBERS, figures):
        name = "foe_points" if n == 4 else "experiment1" if n <= 8 else "experiment2"
        config = re.search(r"<details>.*?<pre>(.*?)</pre></details>", fig, re.S)
        assert config, n
        resolved = html.unescape(config.group(1))
        assert resolved.startswith(f"name: {name}\n"), n
        assert ("n_frames: 3" if n > 4 else "n_points: 2000") in resolved, n
    # The paper's claim beside each measurement: one pair per summary and figure section,
    # before the section's table or figures.
    sections = text.count("<h3>Figure") + text.count("<h2>Summary")
    assert sections == 6 + 2
    assert text.count('<div class="claim">') == sections
    assert text.count('<div class="measured">') == sections
    for part in text.split("<h2>Summary")[1:3]:
        assert part.index('<div class="claim">') < part.index("<table>")
        assert "4 of 4 errors scored against the targets meet them" in part


def test_the_config_of_a_figure_runs(report, tmp_path):
    """The config shown under a figure is the run's, whole: loaded again it gives the same
    experiment (name, stimulus, steps)."""
    import yaml

    from netsim.spec.config import load_config

    text = report.read_text(encoding="utf-8")
    pre = next(p for p in re.findall(r"<details>.*?<pre>(.*?)</pre>", text, re.S)
               if p.startswith("name: experiment1\n"))  # Figure 6's (Figure 4's is first)
    path = tmp_path / "experiment1.resolved.yaml"
    path.write_text(html.unescape(pre), encoding="utf-8")
    exp = load_config(path)
    original = load_config("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    assert exp.name == "experiment1"
    assert yaml.safe_dump(dict(exp.config["stimulus"])) == \
        yaml.safe_dump(dict(original.config["stimulus"]))
    assert exp.config["run"]["steps"] == original.config["run"]["steps"]


@pytest.mark.slow
def test_the_full_reproduction_page_is_under_20_mb_and_loads(tmp_path):
    from netsim.paper import make_paper

    paper = make_paper(tmp_path / "paper", progress=False)
    size = paper["html"].stat().st_size
    assert 1_000_000 < size < 20 * 2 ** 20, size
    assert problems(browse(paper["html"], tmp_path)) == []

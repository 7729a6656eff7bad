"""The report in a real browser: every figure loads and the console stays clean (headless Chromium)."""

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from report_fixtures import small_study

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium is not installed (apt-get install -y chromium)")

#: Where the last screenshot is copied for a person to look at.
SCREENSHOT_COPY = Path(__file__).resolve().parents[1] / "out" / "report-screenshot.png"

_PROBE = """<script>
window.__errors = [];
const _error = console.error;
console.error = function (...args) { window.__errors.push(args.join(" ")); _error.apply(console, args); };
window.addEventListener("error", (e) => {
  const t = e.target;
  window.__errors.push(t && t !== window ? "failed to load " + (t.currentSrc || t.src || t.href || t.tagName) : "error: " + e.message);
}, true);
window.addEventListener("load", () => {
  const images = Array.from(document.images).map((i) => ({alt: i.alt, width: i.naturalWidth, complete: i.complete}));
  const pre = document.createElement("pre");
  pre.id = "probe";
  pre.textContent = JSON.stringify({images: images, errors: window.__errors});
  document.body.appendChild(pre);
});
</script>"""


def _chromium(profile: Path, *args: str) -> subprocess.CompletedProcess:
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--enable-logging=stderr",
        "--v=0",
        f"--user-data-dir={profile}",
    ]
    return subprocess.run([CHROMIUM, *flags, *args], capture_output=True, text=True, timeout=120, check=False)


@pytest.fixture(scope="module")
def small_page(tmp_path_factory):
    """The report of the small shared study (one a_max, a few rho, the comparison at that a_max)."""
    from flexshape.report.render import render_report

    tmp = tmp_path_factory.mktemp("browser")
    return render_report(small_study(), tmp / "out"), tmp


def test_every_figure_loads_and_the_console_is_clean(small_page):
    res, tmp = small_page
    page = res.html.read_text(encoding="utf-8")
    probe = res.html.with_name("probe.html")
    probe.write_text(page.replace("<head>", "<head>" + _PROBE, 1), encoding="utf-8")
    run = _chromium(tmp / "profile-dom", "--virtual-time-budget=20000", "--dump-dom", probe.as_uri())
    found = re.search(r'<pre id="probe">(.*?)</pre>', run.stdout, re.DOTALL)
    assert found, f"the probe did not run; chromium said: {run.stderr[-2000:]}"
    data = json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">"))
    assert len(data["images"]) == page.count("<img ") >= 10
    assert all(i["complete"] and i["width"] > 0 for i in data["images"]), [i["alt"] for i in data["images"] if not i["width"]]
    assert data["errors"] == []
    console = [line for line in run.stderr.splitlines() if "CONSOLE" in line]
    assert console == []


def test_screenshot_of_the_report_is_kept(small_page):
    res, tmp = small_page
    shot = tmp / "report-screenshot.png"
    run = _chromium(tmp / "profile-shot", "--window-size=1280,2200", f"--screenshot={shot}", res.html.as_uri())
    assert shot.exists() and shot.stat().st_size > 10_000, run.stderr[-2000:]
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    SCREENSHOT_COPY.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(shot, SCREENSHOT_COPY)

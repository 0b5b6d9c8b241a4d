"""report.html in a real headless browser (Chromium): copied ALONE into an empty folder, every
image decodes, the summary sheet's fields are there, and a screenshot is taken.

Skipped when no Chromium is installed (Debian: `apt-get install chromium`). Set
ROADSIDE_REPORT_SCREENSHOT=path.png to keep the screenshot for a look.
"""

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
BROWSER = next((b for b in map(shutil.which, BROWSERS) if b), None)
# a real browser and a short impact run: in `make test`, not in `make test-fast`
pytestmark = [pytest.mark.skipif(BROWSER is None, reason="no Chromium on PATH (apt-get install chromium)"),
              pytest.mark.slow]

# written into a copy of the page: once everything has loaded, the images' decoded sizes and
# the sheet's fields go into a <pre> that --dump-dom prints
CHECK = """<script>
window.addEventListener('load', () => {
  const imgs = [...document.images].map(i => ({w: i.naturalWidth, h: i.naturalHeight, ok: i.complete,
                                               data: i.src.startsWith('data:image/png;base64,')}));
  const fields = {};
  document.querySelectorAll('tr[data-field]').forEach(r => {
    fields[r.dataset.field] = r.cells[1].innerText.trim(); });
  const pre = document.createElement('pre'); pre.id = 'roadside-check';
  pre.textContent = JSON.stringify({imgs, fields, title: document.title,
                                    verdicts: document.querySelectorAll('[data-verdict]').length});
  document.body.appendChild(pre);
});
</script>"""
HEADER_FIELDS = ("test_designation", "test_standard", "hardware_requested", "vehicle", "test_inertial_mass_kg",
                 "impact_speed_kmh", "impact_angle_deg", "impact_severity_kj", "body", "restraint",
                 "roadside_version", "git_commit", "contact_end_s", "exit_speed_kmh", "released")


def chromium(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([BROWSER, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                           "--allow-file-access-from-files", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=180)


@pytest.fixture(scope="module")
def alone(tmp_path_factory):
    """report.html of a short MASH 3-61 breakaway run (release, roof strike, belted driver),
    copied alone into an empty folder."""
    from tests.small_runs import breakaway_run

    outcome = breakaway_run(tmp_path_factory.mktemp("run"))
    folder = tmp_path_factory.mktemp("alone")
    shutil.copy(outcome.out_dir / "report.html", folder / "report.html")
    assert [p.name for p in folder.iterdir()] == ["report.html"]
    return folder


def test_every_image_decodes_and_the_header_fields_are_there(alone):
    page = (alone / "report.html").read_text()
    (alone / "checked.html").write_text(page.replace("</body>", CHECK + "</body>"))
    res = chromium("--virtual-time-budget=20000", "--dump-dom", "checked.html", cwd=alone)
    (alone / "checked.html").unlink()
    m = re.search(r"<pre id=\"roadside-check\">(.*?)</pre>", res.stdout, re.S)
    assert m, res.stderr[-2000:]
    check = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&").replace("&lt;", "<")
                       .replace("&gt;", ">"))
    imgs = check["imgs"]
    assert len(imgs) >= 7
    assert all(i["ok"] and i["data"] and i["w"] > 200 and i["h"] > 100 for i in imgs), imgs
    fields = check["fields"]
    missing = [f for f in HEADER_FIELDS if not fields.get(f)]
    assert not missing, (missing, fields)
    assert check["title"].startswith("Test summary: MASH-3-61")
    assert fields["test_inertial_mass_kg"] == "1100 kg" and fields["impact_speed_kmh"] == "100 km/h"
    assert fields["impact_severity_kj"].startswith("n/a (head-on")
    # the roof strike is stated by its impulse and, the 1100C's roof being compliant, its peak force
    assert fields["secondary_impact_impulse_ns"].endswith(" N s") and fields["secondary_impact_peak_force_n"].endswith(" kN")
    # past the support the occupant coasts to the interior: an OIV, no ORA (and why)
    assert fields["oiv_x_mps"].endswith("m/s") and float(fields["flail_coasted_s"].split()[0]) > 0.0
    assert fields["ora_x_g"].startswith("n/a (") and "coasting" in fields["ora_x_g"]
    words = re.sub(r"<[^>]+>", " ", page)
    assert words.index("normal impulse on the roof") < words.index("peak force of one step")
    assert check["verdicts"] == 3  # mash, nchrp350, occupant: the standards the run selects


def test_a_screenshot_of_the_report_alone(alone, tmp_path):
    shot = Path(os.environ.get("ROADSIDE_REPORT_SCREENSHOT") or tmp_path / "report.png")
    res = chromium("--window-size=1280,4000", f"--screenshot={shot}", "report.html", cwd=alone)
    assert shot.is_file(), res.stderr[-2000:]
    from PIL import Image

    image = Image.open(shot).convert("L")
    assert image.size == (1280, 4000)
    # not blank: the sheet's text and the figures make a busy page
    hist = image.histogram()
    assert hist[255] < 0.97 * sum(hist) and sum(hist[:128]) > 0.005 * sum(hist)

"""The book's pages and every FMU's documentation/index.html, opened in a real browser: Debian's
Chromium, headless. Each page must render (a title, text), load every image it has, log nothing to
the console (an error of its scripts, a resource that failed), and link to no missing file. The
pages are loaded one after the other into a frame of a harness page, which reads each page's
document as the browser built it, so one browser serves a whole set of pages. Screenshots of the
book's first page and of ZenerQuarterCar's documentation are kept in target/screenshots/."""
import json
import pathlib
import re
import shutil
import subprocess
import urllib.parse
import zipfile

import pytest

from conftest import FMU_DIR, ROOT

SHOTS = ROOT / "target" / "screenshots"

HARNESS = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><style>body{margin:0}iframe{border:0;width:1280px;height:1600px}</style></head>
<body><iframe id="page"></iframe>
<script>
const pages = PAGES;
const frame = document.getElementById("page");
let next = 0;
frame.onload = () => {
  const d = frame.contentDocument;
  console.log("PAGE-CHECK " + JSON.stringify({
    url: pages[next - 1],
    title: d.title,
    text: d.body ? d.body.innerText.trim().length : 0,
    svgs: d.querySelectorAll("svg").length,
    images: [...d.images].map(i => ({src: i.currentSrc || i.src, ok: i.complete && i.naturalWidth > 0})),
    links: [...d.querySelectorAll("a[href]")].map(a => a.href),
  }));
  load();
};
function load() {
  if (next < pages.length) frame.src = pages[next++];
  else console.log("PAGE-CHECK-DONE");
}
load();
</script></body></html>
"""


def chromium():
    found = shutil.which("chromium")
    if found is None:
        pytest.fail("no chromium: scripts/test.sh installs Debian's package (apt-get install chromium)")
    return found


def run_chromium(url, profile, screenshot=None, budget_ms=60000):
    """Chromium's headless run of `url`; what the pages logged to the console, in order."""
    args = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            # The harness reads each page's document: file URLs of one folder tree are one origin.
            "--allow-file-access-from-files",
            f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0",
            "--window-size=1280,1600", f"--virtual-time-budget={budget_ms}",
            f"--screenshot={screenshot or profile / 'unused.png'}", url]
    p = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    # Chromium writes each console message of any frame as `INFO:CONSOLE(line)] "text", source: url`.
    return re.findall(r':CONSOLE[:(]\d*\)?\] "(.*)", source: (\S*)', p.stderr)


def check_pages(pages, tmp_path):
    """Opens every page (absolute paths) and checks what it shows; returns their reports."""
    harness = tmp_path / "harness.html"
    harness.write_text(HARNESS.replace("PAGES", json.dumps([p.as_uri() for p in pages])))
    messages = run_chromium(harness.as_uri(), tmp_path / "profile")
    reports = [json.loads(text[len("PAGE-CHECK "):]) for text, _ in messages if text.startswith("PAGE-CHECK {")]
    others = [(text, source) for text, source in messages if not text.startswith("PAGE-CHECK")]
    assert others == [], f"console messages: {others}"
    assert ("PAGE-CHECK-DONE", harness.as_uri()) in messages, "the browser stopped before the last page"
    assert [r["url"] for r in reports] == [p.as_uri() for p in pages]
    for report in reports:
        page = report["url"]
        assert report["title"] and report["text"] > 200, f"{page} shows next to nothing: {report}"
        broken = [i["src"] for i in report["images"] if not i["ok"]]
        assert broken == [], f"{page}: images that did not load: {broken}"
        for link in report["links"]:
            url = urllib.parse.urlsplit(link)
            if url.scheme == "file":
                target = pathlib.Path(urllib.parse.unquote(url.path))
                assert target.exists(), f"{page}: link to a missing file {link}"
            else:
                assert url.scheme in ("http", "https", "mailto"), f"{page}: link {link}"
    return reports


def screenshot(url, name, tmp_path):
    SHOTS.mkdir(parents=True, exist_ok=True)
    shot = SHOTS / name
    shot.unlink(missing_ok=True)
    assert run_chromium(url, tmp_path / "profile-shot", screenshot=shot, budget_ms=5000) == []
    # A blank page compresses to a few kilobytes; a page of text and tables does not.
    assert shot.read_bytes().startswith(b"\x89PNG\r\n\x1a\n") and shot.stat().st_size > 30_000, shot


@pytest.mark.xdist_group("browser")
def test_every_page_of_the_book_renders_in_chromium(book, tmp_path):
    # 404.html is for a web server, which serves it at any missing address: its links are
    # relative to the site's root, not to its file. toc.html is the sidebar without scripts,
    # a part of each page (checked there), not a page.
    pages = sorted(p for p in book.glob("*.html") if p.name not in ("404.html", "toc.html"))
    chapters = re.findall(r"\]\(([^)]+\.md)\)", (ROOT / "docs" / "SUMMARY.md").read_text())
    assert {book / c.replace(".md", ".html") for c in chapters} <= set(pages)
    reports = check_pages(pages, tmp_path)
    quarter_car, = [r for r in reports if r["url"].endswith("/quarter-car.html")]
    # mdBook 0.5 writes each picture twice (the second is its click-to-zoom view).
    shown = list(dict.fromkeys(i["src"].rsplit("/", 1)[1] for i in quarter_car["images"]))
    assert shown == ["quarter-car.svg", "quarter-car-step-response.svg", "quarter-car-frequency-response.svg"]
    # mdBook's own scripts and styles: the sidebar with every chapter is on every page.
    assert all(len([link for link in r["links"] if link.endswith(".html")]) >= len(chapters) for r in reports)
    screenshot((book / "index.html").as_uri(), "book-first-page.png", tmp_path)


@pytest.mark.xdist_group("browser")
def test_every_fmus_documentation_page_renders_in_chromium(tmp_path):
    archives = sorted(FMU_DIR.glob("*.fmu")) + sorted((FMU_DIR / "fmi3").glob("*.fmu"))
    assert len(archives) >= 20, archives
    pages = []
    for archive in archives:
        folder = tmp_path / archive.parent.name / archive.stem
        with zipfile.ZipFile(archive) as z:
            z.extractall(folder, [n for n in z.namelist() if n.startswith("documentation/")])
        pages.append(folder / "documentation" / "index.html")
        assert pages[-1].is_file(), f"{archive} has no documentation/index.html"
    reports = check_pages(pages, tmp_path)
    # The quarter car's schematic is drawn inline, in both archives' pages.
    assert [r["svgs"] for a, r in zip(archives, reports) if a.name == "ZenerQuarterCar.fmu"] == [1, 1]
    screenshot(pages[[a.name for a in archives].index("ZenerQuarterCar.fmu")].as_uri(),
               "ZenerQuarterCar-documentation.png", tmp_path)

"""The book (docs/, mdBook) builds without a warning, has every page of docs/ in its summary, and
has no dead link: between its pages, to a heading of a page, to a picture; nor has the README,
whose links GitHub follows into docs/. The links are checked in the HTML mdBook writes (its ids
are the anchors a reader's browser looks for) and, for the README, against the headings' anchors
as GitHub and mdBook both make them."""
import html.parser
import os
import pathlib
import re
import urllib.parse

import pytest

import docs

ROOT = docs.ROOT
DOCS = ROOT / "docs"


class Links(html.parser.HTMLParser):
    """The ids a page defines and the links (href, src) it has."""

    def __init__(self):
        super().__init__()
        self.ids, self.links = set(), []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        for name in ("href", "src"):
            if attrs.get(name):
                self.links.append((tag, attrs[name]))


def parsed(path):
    parser = Links()
    parser.feed(path.read_text())
    return parser


def test_every_page_of_docs_is_in_the_summary_and_every_entry_is_a_page():
    summary = (DOCS / "SUMMARY.md").read_text()
    entries = re.findall(r"\]\(([^)]+\.md)\)", summary)
    assert len(entries) == len(set(entries)), "a page is in the summary twice"
    pages = {p.name for p in DOCS.glob("*.md")} - {"SUMMARY.md"}
    assert set(entries) == pages, (set(entries) ^ pages)


def test_the_book_has_no_dead_link_between_its_pages_nor_to_a_heading(book):
    pages = {p: parsed(p) for p in book.rglob("*.html")}
    chapters = [book / name.replace(".md", ".html") for name in
                re.findall(r"\]\(([^)]+\.md)\)", (DOCS / "SUMMARY.md").read_text())]
    assert all(c in pages for c in chapters), [c for c in chapters if c not in pages]
    checked = 0
    for page, parser in pages.items():
        if page.name in ("print.html", "404.html", "toc.html"):
            continue  # mdBook's own pages, which repeat the chapters' links
        for tag, link in parser.links:
            url = urllib.parse.urlsplit(link)
            if url.scheme or link.startswith("//") or link.startswith("mailto:"):
                continue  # outside the book
            target = page if not url.path else (page.parent / urllib.parse.unquote(url.path)).resolve()
            if target.is_dir():
                target = target / "index.html"
            assert target.is_file(), f"{page.relative_to(book)}: <{tag}> to {link}: no such file"
            if url.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else parsed(target).ids
                assert url.fragment in ids, f"{page.relative_to(book)}: {link}: no such heading"
            checked += 1
    assert checked > 500, checked


def slug(heading):
    """A heading's anchor as GitHub and mdBook make it: lower case, spaces to hyphens, every other
    character that is not a letter, a digit, a hyphen or an underscore left out."""
    text = re.sub(r"[`*]", "", heading).strip().lower()
    return "".join(c if c.isalnum() or c in "-_" else "-" if c.isspace() else "" for c in text)


def anchors(text):
    found, fence = set(), False
    for line in text.splitlines():
        if line.startswith("```"):
            fence = not fence
        elif not fence and re.match(r"#+ ", line):
            found.add(slug(line.split(" ", 1)[1]))
    return found


@pytest.mark.parametrize("page", sorted(docs.PAGES))
def test_every_relative_link_of_a_page_names_a_file_and_a_heading_it_has(page):
    """The Markdown as GitHub shows it: the README's links into docs/ and each page's into the
    others (the book checks the same in its HTML)."""
    here = ROOT / page
    fence = False
    for number, line in enumerate(docs.PAGES[page].splitlines(), start=1):
        if line.startswith("```"):
            fence = not fence
        if fence:
            continue
        for target in re.findall(r"\]\(([^)\s]+)\)", line):
            if re.match(r"[a-z]+:", target):
                continue
            path, _, fragment = target.partition("#")
            file = here if not path else (here.parent / path).resolve()
            assert file.exists(), f"{page}:{number}: {target}: no such file"
            if fragment:
                assert fragment in anchors(file.read_text()), f"{page}:{number}: {target}: no such heading"


def test_the_readme_is_a_front_page_that_links_to_every_chapter():
    readme = docs.PAGES["README.md"]
    assert len(readme.splitlines()) <= 200
    summary = (DOCS / "SUMMARY.md").read_text()
    chapters = set(re.findall(r"\]\(([^)]+\.md)\)", summary)) - {"introduction.md"}
    linked = set(re.findall(r"\]\(docs/([^)#]+\.md)", readme))
    assert chapters <= linked, chapters - linked
    assert os.path.isfile(DOCS / "book.toml")


@pytest.mark.parametrize("svg, model, page, parts, positions", [
    ("quarter-car.svg", "ZenerQuarterCar", "quarter-car.md", {"m_s", "m_u", "k_s", "c_s", "k_tm", "c_tm", "k_t", "c_t"},
     {"road.z", "hub.z", "mount.z", "body.z"}),
    ("corner.svg", "ZenerCorner", "full-vehicle.md", {"m_u", "k_s", "c_s", "k_tm", "c_tm", "k_t", "c_t"},
     {"road.z", "hub.z", "mount.z", "body.z", "mount.force"}),
])
def test_a_flagship_fmus_schematic_names_its_parts_as_the_fmu_does_and_heads_its_page(svg, model, page, parts, positions, tmp_path):
    """Each schematic labels each part with the FMU's own variable name, every mass, spring and
    damper of the model among them; it is scripts/schematics.py's drawing; the FMU's documentation
    page carries the same drawing, and the book's page shows it."""
    import subprocess
    import sys
    import xml.etree.ElementTree as ET
    import zipfile

    from fmpy import read_model_description

    from conftest import FMU_DIR

    text = (DOCS / svg).read_text()
    subprocess.run([sys.executable, str(ROOT / "scripts" / "schematics.py"), *(["corner"] if model == "ZenerCorner" else []),
                    str(tmp_path)], check=True)
    assert (tmp_path / svg).read_text() == text, f"docs/{svg} is not what scripts/schematics.py draws"
    archive = str(FMU_DIR / f"{model}.fmu")
    names = {v.name for v in read_model_description(archive).modelVariables}
    labels = [t.text for t in ET.fromstring(text).iter("{http://www.w3.org/2000/svg}text")
              if t.get("font-family") == "monospace"]
    assert set(labels) <= names, set(labels) - names
    assert parts | positions <= set(labels), (parts | positions) - set(labels)
    for fmu in [archive, str(FMU_DIR / "fmi3" / f"{model}.fmu")]:
        with zipfile.ZipFile(fmu) as z:
            assert f"<figure>\n{text}</figure>" in z.read("documentation/index.html").decode()
    assert f"]({svg})" in (DOCS / page).read_text()

"""The documentation as the tests read it: the README and every page of the book (docs/*.md), each
looked up by a marker or heading that only one page has, so that a recipe's test finds its page
wherever the page is moved."""
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAGES = {str(p.relative_to(ROOT)): p.read_text() for p in
         [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]}


def page_with(marker):
    """(name, text) of the one page that contains `marker`."""
    found = [(name, text) for name, text in PAGES.items() if marker in text]
    assert len(found) == 1, f"{marker!r} is on {[n for n, _ in found] or 'no page'}, not on one page"
    return found[0]


def section(marker):
    """The text of the page that has `marker`, from the marker on."""
    _, text = page_with(marker)
    return text[text.index(marker):]


def sh_commands(marker):
    """The commands of the first sh block after `marker`, without their comments."""
    text = section(marker)
    block = text[text.index("```sh\n") + 6:]
    return [line.split("  #")[0].strip() for line in block[:block.index("```")].splitlines() if line.strip()]

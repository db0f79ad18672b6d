"""The design is in the repo: every citation of a design document names docs/DESIGN.md and a
section (or sub-section) it has."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [*ROOT.glob("simbench/**/*.py"), *ROOT.glob("simbench/**/*.xml"), *ROOT.glob("examples/**/*.py"),
           *ROOT.glob("examples/**/*.md"), ROOT / "README.md", ROOT / "pyproject.toml"]
CITATION = re.compile(r'docs/DESIGN\.md,\s+(?:"([^"]+)"|([A-Z][A-Za-z0-9 /-]+?)\))')


def _sections() -> set[str]:
    heads = re.findall(r"^#{2,4} (?:\d+\. )?(.+?)\s*$", (ROOT / "docs/DESIGN.md").read_text(), re.M)
    return set(heads)


def test_every_design_citation_is_to_a_section_of_docs_design():
    sections = _sections()
    bad, seen = [], 0
    for path in SOURCES:
        text = path.read_text()
        for m in re.finditer(r"DESIGN\.md", text):
            if text[max(0, m.start() - 5):m.start()] != "docs/":
                bad.append(f"{path.relative_to(ROOT)}: cites {text[m.start() - 20:m.end() + 20]!r}")
        for m in CITATION.finditer(text):
            seen += 1
            name = " ".join((m.group(1) or m.group(2)).split())
            if name not in sections:
                bad.append(f"{path.relative_to(ROOT)}: no section {name!r} in docs/DESIGN.md")
    assert bad == []
    assert seen >= 20


def test_the_citation_check_can_fail(tmp_path):
    assert "No such section" not in _sections()
    m = CITATION.search('see (docs/DESIGN.md, "No such section") here')
    assert m and m.group(1) == "No such section"
    m = CITATION.search("see (docs/DESIGN.md, Frames and units) here")
    assert m and m.group(2) == "Frames and units"

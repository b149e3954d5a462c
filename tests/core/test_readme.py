"""The README stays a README (short, Install and a picture near the top, no lab-notebook detail), and
every page and picture the documentation links to exists, down to the heading a link points at."""

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
MAX_LINES, MAX_WORDS = 250, 2500
INSTALL_BY, PICTURE_BY = 60, 30
# the pages the README must point readers to
PAGES = [
    "docs/user-guide.md",
    "docs/operators.md",
    "docs/python-api.md",
    "docs/method.md",
    "docs/platforms.md",
    "bench/RESULTS.md",
    "CHANGELOG.md",
    "DEVELOPING.md",
]

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
PICTURE = re.compile(r"!\[[^\]]*\]\(([^)\s]+)")
TEST_NAME = re.compile(r"\btest_\w+")
# a commit hash: 7-40 hex digits with at least one digit and one letter (not a plain number or word)
HASH = re.compile(r"\b(?=[0-9a-f]*[0-9])(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}\b")
MONTHS = "January|February|March|April|May|June|July|August|September|October|November|December"
DATE = re.compile(
    rf"\b(19|20)\d\d-[01]\d-[0-3]\d\b|\b\d{{1,2}} ({MONTHS}) (19|20)\d\d\b|\b({MONTHS}) \d{{1,2}}, "
    r"(19|20)\d\d\b"
)


def _lines():
    return README.read_text().splitlines()


def _first(lines, pattern):
    return next((i + 1 for i, line in enumerate(lines) if re.search(pattern, line)), None)


def slug(heading: str) -> str:
    """GitHub's anchor for a Markdown heading: lower case, punctuation dropped, spaces to dashes."""
    text = re.sub(r"[`*]", "", heading.strip().lstrip("#").strip()).lower()
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def anchors(page: Path) -> set:
    out, fenced = set(), False
    for line in page.read_text().splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and re.match(r"#{1,6} ", line):
            out.add(slug(line))
    return out


def test_readme_is_at_most_250_lines_and_2500_words():
    text = README.read_text()
    assert len(text.splitlines()) <= MAX_LINES, (
        f"README.md has {len(text.splitlines())} lines (at most {MAX_LINES})"
    )
    assert len(text.split()) <= MAX_WORDS, f"README.md has {len(text.split())} words (at most {MAX_WORDS})"


def test_readme_shows_a_picture_and_install_near_the_top():
    lines = _lines()
    picture = _first(lines, PICTURE.pattern)
    install = _first(lines, r"^#{1,3} Install\b")
    assert picture is not None and picture <= PICTURE_BY, f"first picture on line {picture} (by {PICTURE_BY})"
    assert install is not None and install <= INSTALL_BY, (
        f"Install heading on line {install} (by {INSTALL_BY})"
    )
    body = "\n".join(lines[install : install + 40])
    assert "Install from Disk" in body and "linux_x64" in body and "4.5" in body


def test_readme_names_no_tests_commits_or_dates():
    text = README.read_text()
    for what, pattern in (("test name", TEST_NAME), ("commit hash", HASH), ("date", DATE)):
        found = [m.group(0) for m in pattern.finditer(text)]
        assert not found, f"README.md quotes a {what}: {found[:5]} (these belong in the docs pages)"


def test_readme_links_every_documentation_page():
    targets = {t.split("#")[0] for t in LINK.findall(README.read_text())}
    missing = [p for p in PAGES if p not in targets]
    assert not missing, f"README.md does not link {missing}"


def _check_links(page: Path):
    bad = []
    for target in LINK.findall(page.read_text()):
        if re.match(r"[a-z]+:", target):  # http(s), mailto: not checked offline
            continue
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            bad.append(f"{target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            bad.append(f"{target}: no heading with that anchor")
    return bad


def test_every_link_and_picture_in_the_readme_and_docs_exists():
    pages = [
        README,
        REPO / "DEVELOPING.md",
        REPO / "CHANGELOG.md",
        REPO / "bench" / "RESULTS.md",
        *sorted((REPO / "docs").glob("*.md")),
    ]
    bad = {p.relative_to(REPO).as_posix(): _check_links(p) for p in pages if p.exists()}
    bad = {k: v for k, v in bad.items() if v}
    assert not bad, f"broken links: {bad}"
    for p in PICTURE.findall(README.read_text()):
        assert (REPO / p).is_file() and (REPO / p).stat().st_size > 1000, p


def test_the_checks_catch_what_they_look_for():
    """The patterns find a planted test name, hash and date, and the slug matches GitHub's."""
    assert TEST_NAME.search("see test_planar_reproduction")
    assert HASH.search("main at e1a9839") and not HASH.search("decade 1234567 deadbeef")
    assert DATE.search("on 2026-12-20") and DATE.search("20 December 2026")
    assert slug("## `core` from plain Python") == "core-from-plain-python"
    assert slug("### Long jobs: progress, Esc") == "long-jobs-progress-esc"
    assert slug("## `surface_coordinates`") == "surface_coordinates"

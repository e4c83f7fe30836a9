"""The documentation works from a fresh clone.

No tracked file points outside the repository; every section of docs/design.md that a comment or page names
(``DESIGN_SECTION`` below) is a heading of that page; every relative Markdown link of the README and of
``docs/`` reaches a tracked file (and, for a ``#anchor`` into a Markdown page, one of its headings); every
docs page is linked from the README; and the README stays short enough to read in five minutes.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
README_MAX_LINES = 200

# References to the team's notes beside the repository, which a clone does not have. The words are split so
# that this file does not match itself.
_NOTES, _SHARED = "DE" + "SIGN", "sha" + "red"
OUTSIDE = [
    re.compile(r"\.\./" + _SHARED + r"\b"),
    re.compile(r"/work/" + _SHARED + r"\b"),
    re.compile(r"\b" + _SHARED + "/" + _NOTES),
    re.compile(r"\b" + _NOTES + r"\.md\b"),
    re.compile(r"\b" + _NOTES + r"\s+(section\b|\d)"),
]
DESIGN_SECTION = re.compile(r"docs/design\.md,\s+section\s+'([^']+)'")
LINK = re.compile(r"!?\[[^\]]*\]\(\s*([^)\s]+)(?:\s+\"[^\"]*\")?\s*\)")
FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$", re.M)


def tracked_files() -> list[str]:
    """The files git tracks (what a fresh clone has), relative to the repository."""
    try:
        out = subprocess.run(["git", "-C", str(REPO), "ls-files", "-z"], capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: the tracked files are unknown")
    return [p for p in out.decode().split("\0") if p]


def read_text(path: Path) -> str | None:
    """A text file's contents, or None for a binary one (images, models) or one that is gone."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if b"\0" in data[:8192]:
        return None
    return data.decode("utf-8", errors="replace")


def slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"`|\*\*|\*|_(?=\w)|(?<=\w)_", "", heading).strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(markdown: str) -> set[str]:
    """Every heading anchor of a Markdown page, with GitHub's -1, -2 suffixes for repeated headings."""
    seen: dict[str, int] = {}
    out = set()
    for h in HEADING.findall(FENCE.sub("", markdown)):
        s = slug(h)
        n = seen.get(s, 0)
        seen[s] = n + 1
        out.add(s if n == 0 else f"{s}-{n}")
    return out


def headings(markdown: str) -> set[str]:
    """The heading texts of a Markdown page."""
    return {h.strip() for h in HEADING.findall(FENCE.sub("", markdown))}


def link_problems(page: Path, tracked: set[str], text: str | None = None) -> list[str]:
    """Every relative link of one Markdown page (its text, read unless given) that does not reach a tracked
    file or a heading there."""
    text = read_text(page) or "" if text is None else text
    problems = []
    for target in LINK.findall(FENCE.sub("", text)):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):  # http:, https:, mailto:
            continue
        path_part, _, anchor = target.partition("#")
        where = f"{page.relative_to(REPO)}: ({target})"
        if not path_part:  # an anchor on this page
            if anchor not in anchors(text):
                problems.append(f"{where}: no heading #{anchor} on this page")
            continue
        dest = (page.parent / path_part).resolve()
        try:
            rel = dest.relative_to(REPO).as_posix()
        except ValueError:
            problems.append(f"{where} leaves the repository")
            continue
        if rel not in tracked and not any(t.startswith(rel.rstrip("/") + "/") for t in tracked):
            problems.append(f"{where}: {rel} is not a tracked file or folder")
            continue
        if anchor and dest.suffix == ".md" and anchor not in anchors(read_text(dest) or ""):
            problems.append(f"{where}: no heading #{anchor} in {rel}")
    return problems


def doc_pages(tracked: list[str]) -> list[Path]:
    """README.md and the Markdown pages under docs/ (the committed result tables included)."""
    return [REPO / p for p in tracked if p == "README.md" or (p.startswith("docs/") and p.endswith(".md"))]


def test_no_tracked_file_points_outside_the_repository():
    found = []
    for rel in tracked_files():
        text = read_text(REPO / rel)
        if text is None:
            continue
        for n, line in enumerate(text.splitlines(), 1):
            if any(p.search(line) for p in OUTSIDE):
                found.append(f"{rel}:{n}: {line.strip()[:120]}")
    assert not found, "references outside the repository (point into docs/ instead):\n" + "\n".join(found)


def test_every_design_section_named_in_the_repository_is_a_heading_of_docs_design():
    tracked = tracked_files()
    assert "docs/design.md" in tracked
    known = headings(read_text(REPO / "docs/design.md") or "")
    missing = []
    for rel in tracked:
        text = read_text(REPO / rel)
        for name in DESIGN_SECTION.findall(text or ""):
            name = " ".join(name.split())
            if name not in known:
                missing.append(f"{rel}: '{name}'")
    assert not missing, "sections docs/design.md does not have:\n" + "\n".join(missing)


def test_every_relative_link_of_the_readme_and_docs_resolves():
    tracked = tracked_files()
    pages = doc_pages(tracked)
    assert REPO / "README.md" in pages
    problems = [p for page in pages for p in link_problems(page, set(tracked))]
    assert not problems, "broken links:\n" + "\n".join(problems)


def test_every_docs_page_is_linked_from_the_readme():
    readme = read_text(REPO / "README.md") or ""
    targets = {(REPO / t.partition("#")[0]).resolve() for t in LINK.findall(readme)}
    orphans = [p for p in sorted((REPO / "docs").glob("*.md")) if p.resolve() not in targets]
    assert not orphans, "docs pages no README link reaches: " + ", ".join(p.name for p in orphans)


def test_readme_is_short():
    n = len((REPO / "README.md").read_text().splitlines())
    assert n <= README_MAX_LINES, f"README.md has {n} lines (at most {README_MAX_LINES}): move detail to docs/"


def test_the_link_check_catches_a_bad_link():
    """The checker itself: a missing file, a missing heading and a path out of the repository are caught,
    a good anchor and a web address are not."""
    text = ("# Probe\n[a](nowhere.md) [b](design.md#no-such-heading) [c](../../outside.md) [d](#probe)\n"
            "[e](design.md#layout) [f](https://example.org/x.md)\n")
    problems = link_problems(REPO / "docs" / "_probe.md", set(tracked_files()), text)
    assert len(problems) == 3, problems
    assert "nowhere.md" in problems[0] and "no-such-heading" in problems[1] and "leaves" in problems[2]

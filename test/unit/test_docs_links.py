"""Comments and docs cite the project's own pages (docs/*.md), which a clone contains, not
reference notes it does not ship."""
import pathlib
import re

REPO = pathlib.Path(__file__).resolve().parents[2]
SOURCES = [p for folder in ("src", "config", "launch", "scripts", "test", "docker", "nodes")
           for p in (REPO / folder).rglob("*") if p.is_file() and p.suffix not in (".bag", ".png", ".pyc")]
SOURCES.remove(pathlib.Path(__file__).resolve())


def test_every_cited_page_is_in_the_repository():
    missing = set()
    for path in SOURCES + [REPO / "README.md"]:
        text = path.read_text(errors="ignore")
        for page in set(re.findall(r"docs/([\w-]+\.md)", text)):
            if not (REPO / "docs" / page).is_file():
                missing.add("%s cites %s" % (path.relative_to(REPO), page))
    assert not missing, sorted(missing)


def test_bare_reference_names_are_not_used():
    """`interfaces.md` alone would mean a file beside the source; the pages live in docs/."""
    bare = [str(path.relative_to(REPO)) for path in SOURCES
            if re.search(r"(?<![\w/])(interfaces|watchtowers|maps)\.md", path.read_text(errors="ignore"))]
    assert not bare, bare

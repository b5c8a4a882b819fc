"""Every relative link of the README, the changelog and docs/ names a file that exists and, with
an anchor, a heading of that file (GitHub's slugs): pages move, links must follow."""

import re

import pytest

from conftest import ROOT

PAGES = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\(([^)\s]+)\)")


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(path) -> set[str]:
    text = re.sub(r"```.*?```", "", path.read_text(), flags=re.S)
    return {slug(m) for m in re.findall(r"^#+ (.+)$", text, flags=re.M)}


def test_slugs_are_githubs():
    assert slug("What OpenBLAS's kernels move") == "what-openblass-kernels-move"
    assert slug("Where the paper's 43 % could come from") == "where-the-papers-43--could-come-from"
    assert slug("Mixed precision built: `training.matmul` (2026-12-21, commit 1a3c1db)") == (
        "mixed-precision-built-trainingmatmul-2026-12-21-commit-1a3c1db")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(page):
    bad = []
    for target in LINK.findall(re.sub(r"```.*?```", "", page.read_text(), flags=re.S)):
        if re.match(r"^[a-z]+:", target) or target.startswith("mailto:"):
            continue  # a URL
        file, _, anchor = target.partition("#")
        path = (page.parent / file).resolve() if file else page
        if not path.exists():
            where = path.relative_to(ROOT) if ROOT in path.parents else path
            bad.append(f"{target}: no file {where}")
        elif anchor and path.suffix == ".md" and anchor not in anchors(path):
            bad.append(f"{target}: no heading #{anchor} in {path.name}")
    assert not bad, "\n".join(bad)


def test_the_outputs_index_is_the_workflows():
    """docs/outputs.md's generated block is what the rules write today (a rule added, renamed
    or given other outputs fails this until `snakemake docs` rewrites it)."""
    from auvpaper.config import load_config
    from auvpaper.pipeline.outputs import outputs_markdown

    page = (ROOT / "docs" / "outputs.md").read_text()
    block = re.search(r"<!-- BEGIN outputs -->\n(.*?)\n<!-- END outputs -->", page, re.S)
    assert block, "docs/outputs.md has no outputs block"
    text = re.sub(r"^\*From [^\n]*\*\n\n", "", block.group(1))  # the first line: the run
    assert text == outputs_markdown(ROOT, load_config().methods)


def test_every_rule_of_the_default_run_says_what_it_writes():
    from auvpaper.pipeline.outputs import rule_docs, snakemake_text

    docs = rule_docs(snakemake_text("--list-rules", workdir=ROOT))
    prefixes = ("draw_", "formation_", "variant_", "mechanism_level_", "mechanism_retrained_",
                "more_methods_", "more_seeds_", "mechanism_more_seeds_")
    missing = sorted(r for r, doc in docs.items() if not doc and not r.startswith(prefixes))
    assert not missing, f"rules without a docstring: {missing}"


def test_rule_docs_and_path_patterns():
    from auvpaper.pipeline.outputs import _merge, pattern, rule_docs

    listing = ("all\nreference (The run's values\n    (results/reference.json): what compare "
               "checks.)\ntrain_ippo_seeds1-10 (Train a group.)\n")
    assert rule_docs(listing) == {"all": "", "reference": "The run's values "
                                  "(results/reference.json): what compare checks.",
                                  "train_ippo_seeds1-10": "Train a group."}
    assert pattern("results/eval/ippo/seed3/original.h5") == "results/eval/ippo/seed{s}/original.h5"
    assert pattern("results/demos/e7/optimal.h5") == "results/demos/e{k}/optimal.h5"
    assert _merge(["f/a.png", "f/a.pdf", "f/b.png", "f/b.pdf", "g/c.csv"]) == [
        "f/{a,b}.{pdf,png}", "g/c.csv"]


CITING = [p for pattern in ("src/**/*.py", "workflow/**/*.smk", "workflow/**/*.py",
                            "workflow/report/*.rst", "tests/*.py", "tests/**/*.yaml",
                            "methods/*.yaml", "variants/*.yaml", "formations/*.yaml",
                            "profiles/**/*.yaml", "Snakefile", "config.yaml", "README.md",
                            "docs/*.md")
          for p in sorted(ROOT.glob(pattern))
          if p.is_file() and not p.read_text().startswith("<!-- A copy of")]  # a source's own
CITED_PATH = re.compile(r"(?<![\w/.\-])((?:docs|workflow|src|tests|profiles|methods|variants|"
                        r"formations|\.ci)/[\w./\-]+\w|README\.md|CHANGELOG\.md|config\.yaml)"
                        r"(?![\w{*/])")
CITED_SECTION = re.compile(r"(?<![\w/.\-])(?<!Holodeck's )(docs/[\w\-]+\.md|README(?:\.md)?)[,:]?"
                           r"\s+(?:sections?\s+)?\"([^\"\n]{2,80})\"")
IN_TESTS_ONLY = {"docs/page.md", "workflow/rules/a.smk"}  # files a test makes in a tmp folder


def test_every_path_and_section_cited_in_code_config_and_docs_exists():
    """A file path of the repository named in a comment, docstring or config comment exists,
    and a section cited as `page "Heading"` is a heading of that page (its start), so a moved
    section cannot leave a pointer behind."""
    missing = [f"{f.relative_to(ROOT)}: {m.group(1)}" for f in CITING
               for m in CITED_PATH.finditer(f.read_text())
               if m.group(1) not in IN_TESTS_ONLY and not (ROOT / m.group(1)).exists()]
    assert not missing, "\n".join(missing)
    cited = 0
    for f in CITING:
        for m in CITED_SECTION.finditer(f.read_text()):
            page = ROOT / (m.group(1) if m.group(1).endswith(".md") else m.group(1) + ".md")
            heads = [h.replace("`", "").strip().lower() for h in re.findall(
                r"^#+ (.+)$", re.sub(r"```.*?```", "", page.read_text(), flags=re.S), re.M)]
            section = m.group(2).replace("`", "").strip().lower()
            assert any(h.startswith(section) for h in heads), (
                f"{f.relative_to(ROOT)} cites {m.group(1)} \"{m.group(2)}\": no such heading")
            cited += 1
    assert cited > 10


def test_every_generated_block_and_image_has_its_producer():
    """Each BEGIN marker of the README and docs/ is a block of the registry (rule doc_block
    writes it, `snakemake docs` puts it in its page), in one page; each image a page shows is a
    copy of a run's file under docs/run/ (rule doc_copy), and each file there is one a page
    shows or links: docs/ keeps no copy that nothing reads."""
    from auvpaper.docs.blocks import BLOCKS
    from auvpaper.docs.pages import RUN, shown

    markers = [m for page in PAGES for m in
               re.findall(r"<!-- BEGIN (\w+) -->", page.read_text())]
    assert sorted(markers) == sorted(set(markers)), "a block in two places"
    assert set(markers) == set(BLOCKS)
    run = ROOT / "docs" / RUN
    for page in PAGES:
        for image in re.findall(r"!\[[^]]*\]\(([^)]+\.png)\)", page.read_text()):
            assert (page.parent / image).resolve().is_relative_to(run), (
                f"{page.name} shows {image}, not a copy of a run's file (docs/run/)")
    kept = sorted(p.relative_to(run).as_posix() for p in run.rglob("*") if p.is_file())
    assert kept == shown(ROOT), "docs/run/ holds a copy no page shows, or lacks one"


def test_every_copy_is_an_output_of_a_rule():
    """What docs/run/ shows is a file some rule writes (the dry run of its copies finds a job
    for each), so a renamed output cannot leave a page showing a file no run makes."""
    from auvpaper.docs.pages import shown
    from conftest import run_snakemake

    paths = shown(ROOT)
    proc = run_snakemake("-n", "--forceall", "--quiet", "rules", "--cores", "1", "--",
                         *(f"results/docs/copies/{p}" for p in paths))
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "MissingInput" not in proc.stdout + proc.stderr


def test_the_default_runs_copies_are_outputs_of_its_rules():
    """What docs/ copies from the default run (the copies `snakemake docs` builds in an empty
    folder) are files its rules write (docs/outputs.md)."""
    from conftest import run_snakemake

    page = (ROOT / "docs" / "outputs.md").read_text()
    proc = run_snakemake("-n", "--forceall", "--cores", "1", "docs")
    assert proc.returncode == 0, proc.stderr[-3000:]
    built = set(re.findall(r"output: results/docs/copies/(\S+)", proc.stdout))
    assert "figures/fig08.png" in built and "results/three_d/figures/fig08.png" not in built
    for source in built:
        folder, _, name = source.rpartition("/")
        stem, _, ext = name.rpartition(".")
        listed = rf"`{re.escape(folder)}/(\{{[^}}]*\b{stem}\b[^}}]*\}}|{stem})\."
        assert re.search(listed, page), source


def test_the_pages_are_reference_pages():
    """Dated headings belong in CHANGELOG.md (pre-registrations, "written <date>", and a source's
    version excepted); the README and the speed page stay short enough to read."""
    dated = re.compile(r"^#+ .*(\b20\d\d-\d\d-\d\d\b|\b[0-9a-f]{7,40}\b)")
    bad = [f"{page.relative_to(ROOT)}: {line}" for page in [ROOT / "README.md",
                                                           *sorted((ROOT / "docs").glob("*.md"))]
           for line in page.read_text().splitlines()
           if dated.match(line) and "written 20" not in line and "HEAD " not in line]
    assert not bad, "\n".join(bad)
    assert len((ROOT / "README.md").read_text().splitlines()) <= 300
    assert len((ROOT / "docs" / "speed.md").read_text().splitlines()) <= 150


def _prose_lines(page) -> int:
    """A page's lines outside its generated blocks."""
    inside, count = False, 0
    for line in page.read_text().splitlines():
        if line.startswith("<!-- BEGIN "):
            inside = True
        elif line.startswith("<!-- END "):
            inside = False
        elif not inside:
            count += 1
    return count


def test_the_docs_prose_stays_short():
    """docs/ holds at most 2,000 lines of our own prose: outside the generated blocks, the
    tables copied from a run (docs/run/, not among these pages) and the reference documents kept
    as copies (a first line "<!-- A copy of": the specification, the sourced dynamics notes)."""
    pages = [p for p in sorted((ROOT / "docs").glob("*.md"))
             if not p.read_text().startswith("<!-- A copy of")]
    lines = {p.name: _prose_lines(p) for p in pages}
    assert sum(lines.values()) <= 2000, sorted(lines.items(), key=lambda kv: -kv[1])


# What the docs' rules (docs.smk) read: which targets ran in this folder, each block's and
# copy's inputs, from the registry of auvpaper.docs (functions only, as Snakemake's lint asks).

import glob
import hashlib
import os
import re
from pathlib import Path

from auvpaper.docs.blocks import BLOCKS, WORKFLOW
from auvpaper.docs.pages import shown

DOCS = "results/docs"
DEFAULT = "all"  # the default target: its blocks and copies are always built
SHOWN = shown(Path(workflow.basedir))  # the run's files the pages show (docs/run/<path>)


def target_files(target):
    """The files ``target``'s rule takes, or None where this config defines no such target."""
    if target == WORKFLOW:
        return []
    if target not in {r.name for r in workflow.rules}:
        return None
    return [str(f) for f in getattr(rules, target).input]


def target_ran(target):
    """Whether ``target`` is the default one or ran in this folder (every file it takes here)."""
    files = target_files(target)
    return target == DEFAULT or (files is not None and all(os.path.exists(f) for f in files))


def compared_run(block):
    """The other run's folder a comparison block reads (config docs.before / docs.bf16)."""
    key = BLOCKS[block].compare
    return getattr(STUDY_CONFIG.docs, key) if key else None


def documented(block):
    """Whether ``snakemake docs`` builds ``block`` here (its target ran; its compared run named)."""
    b = BLOCKS[block]
    return target_ran(b.target) and (b.compare is None or compared_run(block) is not None)


def block_inputs(wildcards):
    """What block ``wildcards.block`` reads: its target's files, the default run's record
    (results/reference.json), those of the targets it reads too where they ran, and a compared
    run's tables."""
    b = BLOCKS[wildcards.block]
    files = list(target_files(b.target) or [])
    if b.target != WORKFLOW:  # its first line reads the run's CPU there (docs.pages.provenance)
        files.append("results/reference.json")
    files += [f for t in b.also if target_ran(t) for f in target_files(t)]
    other = compared_run(wildcards.block)
    if other:
        files += [f"{other}/results/{name}" for name in (
            "claims.csv", "table3.csv", "benchmarks_per_rule.csv")]
    return files


def default_files():
    """What the default target's rules write: every output of a rule that makes one of its
    files (a figure beside the table the target names)."""
    wanted = [str(f) for f in rules.all.input]
    makers = [r for r in workflow.rules if any(r.is_producer(f) for f in wanted)]
    return {str(f) for r in makers for f in r.output}


def copied():
    """The run's files `snakemake docs` copies to docs/run/: each one the pages show, the
    default run's always (so it runs first), any other once it is in this folder."""
    made = default_files()
    return [path for path in SHOWN if path in made or os.path.exists(path)]


def workflow_digest():
    """A digest of the workflow's files: the rule graph's and the outputs index's blocks rerun
    when a rule changes."""
    files = ["Snakefile", "config.yaml", *sorted(glob.glob(f"{workflow.basedir}/workflow/**/*.smk",
                                                          recursive=True))]
    digest = hashlib.sha256()
    for path in files:
        digest.update(Path(path).read_bytes())
    return digest.hexdigest()[:16]

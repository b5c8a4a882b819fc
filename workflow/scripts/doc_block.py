"""Rule doc_block: one generated block of README.md or docs/ from this folder's run.

Input: the files of the target the block documents (auvpaper.docs.blocks.BLOCKS). Output:
results/docs/{block}.md, its first line the run it came from; empty where the builder has
nothing to show (the page keeps what it shows). Config: all of it (the pages show every part).
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from pathlib import Path

from auvpaper.docs.blocks import BLOCKS, build
from auvpaper.docs.pages import provenance
from auvpaper.io import write_text
from auvpaper.pipeline.reads import job_config

run = Path(".").resolve()
name = snakemake.wildcards.block
with job_config(snakemake):
    b = BLOCKS[name]
    other = Path(snakemake.params.other).resolve() if b.compare else None
    text = build(name, run, other)
    first = provenance(run, b.target, [Path(p).resolve() for p in snakemake.input])
    write_text(snakemake.output[0], "" if text is None else f"{first}\n\n{text.rstrip()}\n")

"""Rule docs: write the blocks and copies of results/docs/ into README.md and docs/.

Input: results/docs/{block}.md (rule doc_block; an empty one keeps what its page shows) and
results/docs/copies/{path} (rule doc_copy), written to docs/run/{path}. Config: none.
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from pathlib import Path

from auvpaper.docs.pages import RUN, write_pages
from auvpaper.pipeline.reads import job_config

root = Path(".").resolve()
copies = Path("results/docs/copies").resolve()
with job_config(snakemake):
    blocks = {Path(p).stem: Path(p).read_text() for p in snakemake.input.blocks}
    blocks = {name: text for name, text in blocks.items() if text.strip()}
    shown = {f"{RUN}/{Path(p).resolve().relative_to(copies).as_posix()}": Path(p)
             for p in snakemake.input.copies}
    write_pages(root, blocks, shown)
    print(f"wrote {len(blocks)} blocks and {len(snakemake.input.copies)} copies into README.md "
          "and docs/")

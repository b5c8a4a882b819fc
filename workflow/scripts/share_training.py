"""Rules variant_{name}_training: a study variant that shares the nominal training
(``auvpaper.variants.shares_training``) gets the nominal study's experts, selections,
demonstrations and runs as hard links in its own folder, instead of training them again.

Inputs: the nominal training files; outputs: the same files under the variant's prefix, in the
same order."""

from auvpaper.io import link_file, redirect_output

with redirect_output(snakemake.log[0]):
    pairs = zip(snakemake.input, snakemake.output, strict=True)  # the rule pairs them in order
    ways = [link_file(src, dst) for src, dst in pairs]
    print(f"{snakemake.params.variant}: {ways.count('link')} nominal training files linked, "
          f"{ways.count('copy')} copied")

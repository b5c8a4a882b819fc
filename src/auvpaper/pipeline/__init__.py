"""What serves the Snakemake workflow rather than the experiment: which config each job reads."""

"""What serves the Snakemake workflow rather than the experiment: the results folder's layout
(study), the study variants, which config each job reads (reads), the code digests that are
rerun triggers (provenance), the robustness sweeps' overlays (sweeps) and resuming an
interrupted run (resume). It imports config and io only, so every layer may use it."""

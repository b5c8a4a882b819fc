"""How many training jobs each stage splits into when ``seeds_per_job`` is ``auto``: from the
number of jobs that can run at once (``--cores`` on one machine), so that the critical path
(experts -> selection -> demonstrations -> the imitation methods -> evaluation) shrinks with
cores. A run's results do not depend on its group (every run is bit-identical alone or stacked),
so the split changes times only, and changing ``--cores`` reruns nothing.

The rule, per stage (docs/speed.md "Jobs and cores"):
- the experts start first and everything imitated waits for them: one job per core, at most one
  per replicate;
- a method that reads demonstrations or another method's policies runs after the experts, beside
  the other such methods: the cores shared among the stage's PPO-trained methods (MAGAIL; BC
  trains in seconds and gets as many jobs, short ones that fill the gaps);
- a method that reads neither (IPPO) runs beside the experts, on the cores they leave.
Each stage keeps at least one job per method: a whole batch where a core is not free (stacking
ten runs in one process makes each 1.2-1.6x cheaper, docs/speed.md, but one more core halves
the time).
"""

from __future__ import annotations

from collections.abc import Iterable

from auvpaper.config import AUTO, PPO_KINDS, Config, split_seeds

EXPERTS = "experts"  # the key of the expert stage in ``training_jobs``


def parallel_jobs(cores: int | None, local: bool, remote: bool) -> int | None:
    """The jobs that run at once: the cores Snakemake is given on one machine; None (no
    limit) through a cluster executor and inside its jobs, where a job's own cores say
    nothing about the run's. Both the submitting process and each cluster job read the
    workflow, so both must split the same way: with None every seed is a job of its own."""
    if remote or not local:
        return None
    return max(1, int(cores or 1))


def _stage_jobs(parallel: int | None, competing: int, seeds: int) -> int:
    """Jobs for one method of a stage where ``competing`` methods share ``parallel`` cores."""
    if parallel is None:
        return seeds
    return max(1, min(seeds, parallel // max(1, competing)))


def training_jobs(config: Config, parallel: int | None,
                  trained: Iterable[str] | None = None,
                  experts_trained: bool = True) -> dict[str, int]:
    """Jobs per stage for ``seeds_per_job: auto``: ``EXPERTS`` and every method of ``trained``
    (default: all of the config's) -> its number of jobs (the module's rule). A study that
    shares the nominal experts (``experts_trained`` False) leaves their cores to its methods."""
    trained = list(config.methods if trained is None else trained)
    seeds = len(config.runs.seeds)
    experts = _stage_jobs(parallel, 1, len(config.experts.seeds))
    if config.experts.seeds_per_job != AUTO:  # a number: the cores the experts' jobs take
        experts = len(split_seeds(config.experts.seeds, config.experts.seeds_per_job))
    if not experts_trained:
        experts = 0
    after = [m for m in trained if config.methods[m].demos or config.methods[m].init]
    beside = [m for m in trained if m not in after]
    left = None if parallel is None else max(0, parallel - experts)
    jobs = {EXPERTS: experts}
    for stage, cores in ((after, parallel), (beside, left)):
        heavy = sum(config.methods[m].kind in PPO_KINDS for m in stage)
        jobs.update({m: _stage_jobs(cores, heavy, seeds) for m in stage})
    return jobs


def describe(config: Config, parallel: int | None) -> str:
    """One line: the split at ``parallel`` jobs at once (``snakemake`` prints it when a
    ``seeds_per_job`` is auto)."""
    jobs = training_jobs(config, parallel)
    at = "no limit (a cluster)" if parallel is None else f"{parallel} at once"
    parts = [f"{name} {n}" for name, n in jobs.items()]
    return f"training jobs for {at}: " + ", ".join(parts)


__all__ = ["AUTO", "EXPERTS", "describe", "parallel_jobs", "training_jobs"]

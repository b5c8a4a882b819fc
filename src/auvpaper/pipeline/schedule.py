"""The default run's schedule at any number of cores, from one measured run: the jobs and their
dependencies from Snakemake's own dry run at those cores (``snakemake -n --verbose --forceall
--cores N``, which splits the training jobs as that run would, ``auvpaper.pipeline.jobs``),
each job's time from the measured run's log, and a simulation of Snakemake's greedy scheduler
(highest priority first among the jobs whose inputs exist, then the order Snakemake lists them).

A job the measured run did not have (a seed group of another size) gets a time from its
method's measured group: the job's start-up plus the measured per-run time, scaled by the
per-run cost of stacking that many runs in one process (``stacking``, measured with ``auvpaper
bench train --seeds 1 2 5 10``; evaluations scale linearly).
"""

from __future__ import annotations

import heapq
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

_STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
_RULE = re.compile(r"^(?:local)?rule (\S+):$")
_FINISHED = re.compile(r"^Finished jobid: (\d+)")
_GROUP = re.compile(r"^(train|evaluate)_(.+)_seeds\d+(?:-\d+)?$")
_RUN_DIR = re.compile(r"/(?:seed|e)(\d+)/")
START_S = 8.0  # s, a job's start-up (Python, torch, the kernels' cache) where none was measured


@dataclass
class Job:
    """One job of a Snakemake log or dry run: its rule, files, priority, threads and (in a
    run's log) its start and end."""

    jobid: int
    rule: str
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()
    priority: int = 0
    threads: int = 1
    start: datetime | None = None
    end: datetime | None = None
    fields: dict = field(default_factory=dict)

    @property
    def key(self) -> str:
        """The job's identity across runs and dry runs: its rule and first output (a seed
        group's rule names its seeds: another split is another job)."""
        return f"{self.rule}|{self.outputs[0] if self.outputs else ''}"

    @property
    def seconds(self) -> float | None:
        """Wall time in the run's log (None in a dry run)."""
        if self.start is None or self.end is None:
            return None
        return (self.end - self.start).total_seconds()

    @property
    def group(self) -> tuple[str, str, int] | None:
        """(train | evaluate, method or "expert", number of runs) of a seed-group job."""
        m = _GROUP.match(self.rule)
        if not m:
            return None
        runs = {int(s) for s in _RUN_DIR.findall(" ".join(self.outputs))}
        return m.group(1), m.group(2), max(1, len(runs))


def parse_jobs(text: str) -> list[Job]:
    """Every job of a Snakemake run's log or a verbose dry run, in the order listed."""
    jobs: dict[int, Job] = {}
    current: Job | None = None
    stamp: datetime | None = None
    pending: list[Job] = []
    for line in text.splitlines():
        if m := _STAMP.match(line.strip()):
            stamp = datetime.strptime(" ".join(m.group(1).split()), "%a %b %d %H:%M:%S %Y")
            current = None
        elif m := _RULE.match(line.strip()):
            current = Job(jobid=-1, rule=m.group(1), start=stamp)
            pending.append(current)
        elif m := _FINISHED.match(line.strip()):
            job = jobs.get(int(m.group(1)))
            if job is not None:
                job.end = stamp
        elif current is not None and line.startswith("    ") and ": " in line:
            name, value = line.strip().split(": ", 1)
            current.fields[name] = value
            if name == "jobid":
                current.jobid = int(value)
                jobs[current.jobid] = current
            elif name in ("input", "output"):
                files = tuple(v.strip() for v in value.split(","))
                setattr(current, f"{name}s", files)
            elif name in ("priority", "threads"):
                setattr(current, name, int(value))
    return [j for j in pending if j.jobid >= 0]


def dependencies(jobs: list[Job]) -> dict[int, set[int]]:
    """jobid -> the jobids whose outputs it reads."""
    producer = {out: j.jobid for j in jobs for out in j.outputs}
    return {j.jobid: {producer[f] for f in j.inputs if f in producer and producer[f] != j.jobid}
            for j in jobs}


def interpolate(table: Mapping[int, float], runs: int) -> float:
    """A per-run cost factor at ``runs`` from a table {runs: factor} (linear in log runs,
    constant beyond its ends)."""
    import math

    points = sorted(table.items())
    if runs <= points[0][0]:
        return points[0][1]
    if runs >= points[-1][0]:
        return points[-1][1]
    for (a, fa), (b, fb) in zip(points[:-1], points[1:], strict=True):
        if a <= runs <= b:
            w = (math.log(runs) - math.log(a)) / (math.log(b) - math.log(a))
            return fa + w * (fb - fa)
    raise AssertionError("unreachable")


def durations(jobs: list[Job], measured: list[Job], stacking: Mapping[str, Mapping[int, float]],
              kinds: Mapping[str, str], start_s: float = START_S) -> dict[int, float]:
    """Seconds of each of ``jobs`` (a dry run's): the measured job of the same ``key``,
    else, for a seed group, its method's measured group rescaled (the module's model), else
    the median of the measured jobs of its rule. ``kinds``: method -> the key of ``stacking``
    its training scales with (experts: "expert")."""
    by_key = {j.key: j.seconds for j in measured if j.seconds is not None}
    groups: dict[tuple[str, str], tuple[int, float]] = {}
    by_rule: dict[str, list[float]] = {}
    for j in measured:
        if j.seconds is None:
            continue
        by_rule.setdefault(j.rule, []).append(j.seconds)
        if j.group:
            stage, method, runs = j.group
            groups[(stage, method)] = (runs, j.seconds)
    out = {}
    for j in jobs:
        if j.key in by_key:
            out[j.jobid] = by_key[j.key]
        elif j.group and (j.group[0], j.group[1]) in groups:
            stage, method, runs = j.group
            runs0, seconds0 = groups[(stage, method)]
            per_run = max(0.0, seconds0 - start_s) / runs0
            scale = 1.0
            if stage == "train" and kinds.get(method) in stacking:
                table = stacking[kinds[method]]
                scale = interpolate(table, runs) / interpolate(table, runs0)
            out[j.jobid] = start_s + per_run * runs * scale
        elif j.rule in by_rule:
            values = sorted(by_rule[j.rule])
            out[j.jobid] = values[len(values) // 2]
        else:
            out[j.jobid] = 0.0  # e.g. the target rule "all"
    return out


def simulate(jobs: list[Job], seconds: Mapping[int, float], cores: int) -> dict:
    """Greedy list scheduling of ``jobs`` on ``cores``: whenever cores are free, start the
    ready job of highest priority (ties, and jobs ending at once: by ``Job.key``, so the
    schedule does not depend on the order or the ids a dry run happens to list them in).
    Returns the makespan, each job's (start, end) and the busy core-seconds."""
    order = {j.jobid: k for k, j in enumerate(sorted(jobs, key=lambda j: j.key))}
    deps = dependencies(jobs)
    waiting = {j.jobid: len(deps[j.jobid]) for j in jobs}
    users: dict[int, list[int]] = {j.jobid: [] for j in jobs}
    for jid, ds in deps.items():
        for d in ds:
            users[d].append(jid)
    threads = {j.jobid: min(cores, max(1, j.threads)) for j in jobs}
    priority = {j.jobid: j.priority for j in jobs}
    ready = [(-priority[j], order[j], j) for j, n in waiting.items() if n == 0]
    heapq.heapify(ready)
    running: list[tuple[float, int]] = []
    free, now, times = cores, 0.0, {}
    while ready or running:
        while ready and threads[ready[0][2]] <= free:
            _, _, jid = heapq.heappop(ready)
            free -= threads[jid]
            times[jid] = (now, now + seconds[jid])
            heapq.heappush(running, (now + seconds[jid], order[jid], jid))
        if not running:
            raise ValueError("a job needs more threads than the cores simulated")
        now, _, jid = heapq.heappop(running)
        free += threads[jid]
        for user in users[jid]:
            waiting[user] -= 1
            if waiting[user] == 0:
                heapq.heappush(ready, (-priority[user], order[user], user))
    busy = sum(seconds[j] * threads[j] for j in times)
    return {"cores": cores, "makespan_s": now, "busy_core_s": busy, "jobs": len(times),
            "times": times}


def critical_path(jobs: list[Job], seconds: Mapping[int, float]) -> tuple[float, list[str]]:
    """The longest chain of dependent jobs: its seconds and its rules, first to last (the
    makespan no number of cores goes below)."""
    deps = dependencies(jobs)
    by_id = {j.jobid: j for j in jobs}
    finish: dict[int, tuple[float, int | None]] = {}

    def visit(jid: int) -> float:
        if jid not in finish:
            best = max(((visit(d), d) for d in deps[jid]), default=(0.0, None))
            finish[jid] = (best[0] + seconds[jid], best[1])
        return finish[jid][0]

    end = max(jobs, key=lambda j: visit(j.jobid)).jobid
    chain, jid = [], end
    while jid is not None:
        chain.append(by_id[jid].rule)
        jid = finish[jid][1]
    return finish[end][0], chain[::-1]


def run_log(run, target: str = "all") -> Path:
    """The Snakemake log of ``run``'s run of ``target`` (``.snakemake/log/``): of the complete
    ones (that ran the target's rule and reached "100%"), the one that ran the most jobs, the
    newest of those, so a later re-judge of a few jobs, `snakemake docs` or another target's run
    is not taken for the run that built it; a clear error when there is none."""
    folder = Path(run) / ".snakemake" / "log"
    logs = sorted(folder.glob("*.snakemake.log"), reverse=True) if folder.is_dir() else []
    ran = re.compile(rf"^(?:local)?rule {re.escape(target)}:$", re.M)
    best, most = None, -1
    for log in logs:
        text = log.read_text(errors="replace")
        if "steps (100%) done" in text and ran.search(text):
            jobs = len(re.findall(r"^Finished jobid", text, re.M))
            if jobs > most:
                best, most = log, jobs
    if best is None:
        raise FileNotFoundError(f"no complete Snakemake log of target {target!r} in {folder} "
                                "(a finished run writes one: `snakemake --cores 2` there "
                                "first, or pass --log)")
    return best


def dry_run(cores: int, workdir=".", configfiles=()) -> list[Job]:
    """The jobs of the default target at ``cores`` (a verbose forced dry run in ``workdir``:
    the training jobs split as a run at that many cores would)."""
    import subprocess

    cmd = ["snakemake", "-n", "--forceall", "--verbose", "--cores", str(cores)]
    if configfiles:
        cmd += ["--configfile", *map(str, configfiles)]
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        raise RuntimeError(f"`{' '.join(cmd)}` failed in {workdir}:\n{proc.stderr[-2000:]}")
    return parse_jobs(proc.stdout + proc.stderr)


def load_stacking(paths) -> dict[str, dict[int, float]]:
    """The stacking factors (``stacking_table``) of ``auvpaper bench train --json`` files."""
    import json

    results: list[dict] = []
    for path in paths:
        data = json.loads(Path(path).read_text())
        results += data if isinstance(data, list) else [data]
    return stacking_table(results)


def stacking_table(bench_results: list[dict]) -> dict[str, dict[int, float]]:
    """Per-run cost factors from ``auvpaper bench train --json`` results: for each method
    kind, {runs in the group: the per-run time relative to a run alone} (runs / aggregate
    episodes per second, over the same at one run; the smallest group if none of one)."""
    by_kind: dict[str, dict[int, float]] = {}
    for r in bench_results:
        kind = r.get("kind") or r["method"]
        by_kind.setdefault(kind, {})[int(r["seeds"])] = r["seeds"] / r["episodes_per_s"]
    out = {}
    for kind, times in by_kind.items():
        base = times[min(times)] / min(times)
        out[kind] = {runs: (t / runs) / base for runs, t in sorted(times.items())}
    return out


def schedules(measured: list[Job], dry_runs: Mapping[int, list[Job]],
              stacking: Mapping[str, Mapping[int, float]], kinds: Mapping[str, str]) -> list[dict]:
    """One row per core count: the simulated makespan, busy core-seconds, the critical path
    and the speed-up over two cores (a laptop's; the smallest count simulated without 2)."""
    rows = []
    for cores, jobs in sorted(dry_runs.items()):
        seconds = durations(jobs, measured, stacking, kinds)
        result = simulate(jobs, seconds, cores)
        path_s, path = critical_path(jobs, seconds)
        rows.append({"cores": cores, "jobs": result["jobs"], "makespan_s": result["makespan_s"],
                     "busy_core_s": result["busy_core_s"], "critical_path_s": path_s,
                     "critical_path": path})
    base = next((r for r in rows if r["cores"] == 2), rows[0])
    for row in rows:
        row["speedup"] = base["makespan_s"] / row["makespan_s"]
        row["speedup_over"] = base["cores"]
    return rows


def schedule_markdown(rows: list[dict], log: Path, cpu: str) -> str:
    """The schedule table (``schedules``) in markdown, with where its job times came from."""
    lines = [f"Simulated from the job times of `{log.name}` ({cpu}); a seed group of another "
             "size rescaled by the measured stacking factors:", "",
             f"| cores | jobs | makespan | speed-up over {rows[0]['speedup_over']} | busy core-min "
             "| critical path | through |", "|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        path = " → ".join(dict.fromkeys(_rule_family(x) for x in r["critical_path"]))
        lines.append(f"| {r['cores']} | {r['jobs']} | {r['makespan_s'] / 60:.1f} min | "
                     f"{r['speedup']:.2f}x | {r['busy_core_s'] / 60:.0f} | "
                     f"{r['critical_path_s'] / 60:.1f} min | {path} |")
    return "\n".join(lines)


def _rule_family(rule: str) -> str:
    """A rule's name without its seed group (``train_expert_seeds0-4`` -> ``train_expert``)."""
    return re.sub(r"_seeds\d+(?:-\d+)?$", "", rule)


def run_wall(run, target: str = "all") -> str:
    """The wall time of ``run``'s last complete Snakemake run of ``target``, from its log: the
    first job's start to the last job's end, e.g. "37 min 52 s"."""
    jobs = parse_jobs(run_log(run, target).read_text(errors="replace"))
    starts = [j.start for j in jobs if j.start is not None]
    ends = [j.end for j in jobs if j.end is not None]
    if not starts or not ends:
        raise ValueError(f"{run_log(run, target)} holds no finished job")
    seconds = round((max(ends) - min(starts)).total_seconds())
    return f"{seconds // 60} min {seconds % 60} s"

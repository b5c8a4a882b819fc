"""Jobs by cores (seeds_per_job: auto) and the schedule simulated from a run's log."""

from datetime import datetime

import pytest

from auvpaper.config import load_config, split_seeds
from auvpaper.pipeline import jobs, schedule


def test_auto_splits_into_near_equal_consecutive_groups():
    assert split_seeds(range(1, 11), "auto", 3) == ((1, 2, 3, 4), (5, 6, 7), (8, 9, 10))
    assert split_seeds(range(1, 11), "auto", 1) == (tuple(range(1, 11)),)
    assert split_seeds([4, 7], "auto", 16) == ((4,), (7,))  # at most one group per seed
    assert split_seeds(range(5), 2) == ((0, 1), (2, 3), (4,))  # a number: as before


def test_training_jobs_follow_the_stages_and_the_cores():
    config = load_config()  # ten experts, three MAGAIL + BC after them, two IPPO beside them
    two = jobs.training_jobs(config, 2)
    assert two[jobs.EXPERTS] == 2 and two["magail_optimal"] == 1 and two["ippo"] == 1
    sixteen = jobs.training_jobs(config, 16)
    assert sixteen[jobs.EXPERTS] == 10  # one per replicate
    assert sixteen["magail_optimal"] == 5 and sixteen["bc"] == 5  # 16 // 3 MAGAIL methods
    assert sixteen["ippo"] == 3  # (16 - 10 cores the experts take) // 2 IPPO methods
    assert set(jobs.training_jobs(config, None).values()) == {10}  # a cluster: a job per seed


def test_parallel_jobs_are_the_cores_on_one_machine_and_unlimited_on_a_cluster():
    assert jobs.parallel_jobs(4, local=True, remote=False) == 4
    assert jobs.parallel_jobs(None, local=True, remote=False) == 1
    # the submitting process and each cluster job must split alike, whatever their cores
    assert jobs.parallel_jobs(50, local=False, remote=False) is None
    assert jobs.parallel_jobs(1, local=True, remote=True) is None


def test_bad_seeds_per_job_names_the_key():
    from auvpaper.config import ConfigError

    with pytest.raises(ConfigError, match="runs.seeds_per_job.*'many'"):
        load_config(overrides={"runs": {"seeds_per_job": "many"}})


LOG = """\
[Thu Dec 24 01:00:00 2026]
localrule train_expert_seeds0-1:
    output: results/experts/e0/train/curve.csv, results/experts/e1/train/curve.csv
    jobid: 1
    priority: 10
[Thu Dec 24 01:00:00 2026]
localrule train_ippo_seeds1-2:
    output: results/runs/ippo/seed1/curve.csv, results/runs/ippo/seed2/curve.csv
    jobid: 2
    priority: 2
[Thu Dec 24 01:01:40 2026]
Finished jobid: 1 (Rule: train_expert_seeds0-1)
[Thu Dec 24 01:01:40 2026]
localrule select_experts:
    input: results/experts/e0/train/curve.csv
    output: results/experts/e0/selection.csv
    jobid: 3
[Thu Dec 24 01:02:00 2026]
Finished jobid: 3 (Rule: select_experts)
[Thu Dec 24 01:03:20 2026]
Finished jobid: 2 (Rule: train_ippo_seeds1-2)
"""


def test_parse_jobs_reads_files_priorities_and_times():
    parsed = {j.jobid: j for j in schedule.parse_jobs(LOG)}
    assert parsed[1].rule == "train_expert_seeds0-1" and parsed[1].priority == 10
    assert parsed[1].seconds == 100 and parsed[2].seconds == 200 and parsed[3].seconds == 20
    assert parsed[3].inputs == ("results/experts/e0/train/curve.csv",)
    assert parsed[1].group == ("train", "expert", 2) and parsed[3].group is None
    assert parsed[1].start == datetime(2026, 12, 24, 1, 0, 0)
    assert schedule.dependencies(list(parsed.values()))[3] == {1}


def test_simulation_respects_dependencies_cores_and_priority():
    run = schedule.parse_jobs(LOG)
    seconds = {1: 100.0, 2: 200.0, 3: 20.0}
    one = schedule.simulate(run, seconds, cores=1)
    assert one["makespan_s"] == 320 and one["busy_core_s"] == 320
    assert one["times"][1] == (0, 100)  # priority 10 before the IPPO job's 2
    assert one["times"][3][0] >= one["times"][1][1]  # after its input
    two = schedule.simulate(run, seconds, cores=2)
    assert two["makespan_s"] == 200
    assert schedule.critical_path(run, seconds) == (200, ["train_ippo_seeds1-2"])


def test_an_unmeasured_seed_group_is_rescaled_by_runs_and_stacking():
    measured = schedule.parse_jobs(LOG)
    alone = schedule.Job(jobid=7, rule="train_expert_seeds0",
                         outputs=("results/experts/e0/train/curve.csv",))
    stacking = {"ippo": {1: 1.0, 2: 0.8}}  # a run alone costs 1 / 0.8 of a run in two
    seconds = schedule.durations([alone], measured, stacking, {"expert": "ippo"}, start_s=4.0)
    assert seconds[7] == pytest.approx(4.0 + (100 - 4.0) / 2 / 0.8)
    measured_again = schedule.durations(measured, measured, stacking, {"expert": "ippo"})
    assert measured_again == {1: 100.0, 2: 200.0, 3: 20.0}


def test_stacking_table_from_bench_train_results():
    results = [{"kind": "magail", "method": "m", "seeds": 1, "episodes_per_s": 10.0},
               {"kind": "magail", "method": "m", "seeds": 10, "episodes_per_s": 50.0}]
    assert schedule.stacking_table(results) == {"magail": {1: 1.0, 10: pytest.approx(0.2)}}
    assert schedule.interpolate({1: 1.0, 10: 0.5}, 100) == 0.5
    assert schedule.interpolate({1: 1.0, 100: 0.0}, 10) == pytest.approx(0.5)


def test_schedule_markdown_names_each_stage_of_the_critical_path_once(tmp_path):
    rows = schedule.schedules(schedule.parse_jobs(LOG),
                              {1: schedule.parse_jobs(LOG), 2: schedule.parse_jobs(LOG)},
                              {}, {"expert": "ippo"})
    assert [r["speedup"] for r in rows] == [200 / 320, 1.0]  # over two cores
    text = schedule.schedule_markdown(rows, tmp_path / "x.snakemake.log", "some CPU")
    assert "`x.snakemake.log` (some CPU)" in text and "speed-up over 2 |" in text
    assert "| 1 | 3 | 5.3 min | 0.62x | 5 | 3.3 min | train_ippo |" in text


def test_run_log_is_the_complete_one_that_built_the_target(tmp_path):
    """Of the complete logs of a target, the one that ran the most jobs (the newest of those):
    a later re-judge of a few jobs is not the run's time."""
    folder = tmp_path / ".snakemake" / "log"
    folder.mkdir(parents=True)
    done = "Finished jobid: 1 (Rule: x)\n"
    (folder / "2026-12-24T010000.000000.snakemake.log").write_text(
        "localrule all:\n" + done * 62 + "62 of 62 steps (100%) done")
    (folder / "2026-12-24T020000.000000.snakemake.log").write_text(
        "localrule all:\n" + done * 3 + "3 of 62 steps (5%) done")  # interrupted
    (folder / "2026-12-24T030000.000000.snakemake.log").write_text(
        "localrule docs:\n" + done + "1 of 1 steps (100%) done")  # another target
    (folder / "2026-12-24T040000.000000.snakemake.log").write_text(
        "localrule all:\n" + done * 5 + "5 of 5 steps (100%) done")  # a re-judge of 5 jobs
    assert schedule.run_log(tmp_path).name.startswith("2026-12-24T01")
    assert schedule.run_log(tmp_path, "docs").name.startswith("2026-12-24T03")
    (folder / "2026-12-24T050000.000000.snakemake.log").write_text(
        "localrule all:\n" + done * 62 + "62 of 62 steps (100%) done")  # built again
    assert schedule.run_log(tmp_path).name.startswith("2026-12-24T05")
    with pytest.raises(FileNotFoundError, match="no complete Snakemake log"):
        schedule.run_log(tmp_path / "elsewhere")


def test_the_schedule_does_not_depend_on_the_dry_runs_listing_order():
    """Snakemake lists a dry run's jobs, and numbers them, in no fixed order: the same jobs
    listed and numbered otherwise give the same makespan and the same start of each job (the
    docs' 4- and 8-core makespans moved by 0.1 min between regenerations)."""
    import random

    jobs = [schedule.Job(jobid=k, rule=f"train_{k}", outputs=(f"results/{k}.csv",),
                         inputs=(f"results/{k - 4}.csv",) if k >= 4 else ())
            for k in range(12)]
    seconds = {j.jobid: 10.0 * (1 + j.jobid % 3) for j in jobs}  # many equal ends and ties
    reference = schedule.simulate(jobs, seconds, cores=2)
    by_key = {j.key: reference["times"][j.jobid] for j in jobs}
    rng = random.Random(0)
    for _ in range(5):
        ids = list(range(100, 112))
        rng.shuffle(ids)
        renumbered = {j.jobid: new for j, new in zip(jobs, ids, strict=True)}
        listed = [schedule.Job(jobid=renumbered[j.jobid], rule=j.rule, outputs=j.outputs,
                               inputs=j.inputs) for j in jobs]
        rng.shuffle(listed)
        again = schedule.simulate(listed, {renumbered[k]: v for k, v in seconds.items()}, 2)
        assert again["makespan_s"] == reference["makespan_s"]
        assert {j.key: again["times"][j.jobid] for j in listed} == by_key

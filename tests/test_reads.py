"""What each job reads of the config is declared once (auvpaper.pipeline.reads.READS): the
declarations resolve to the rules' params, the recorder sees every kind of read, a job that
reads an undeclared path fails, and every job of the CI run was checked."""

import dataclasses
import re
from pathlib import Path
from types import SimpleNamespace

import pytest

from auvpaper.config import ConfigError, with_followers
from auvpaper.pipeline import reads
from auvpaper.pipeline.reads import (
    CHECK_ENV,
    CHECKED,
    READS,
    declared,
    job_config,
    recording,
    undeclared,
)

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "workflow" / "scripts"


def test_templates_resolve_names_and_references(config):
    raw = config.merged
    paths = declared("train_run:magail", raw, method="magail_optimal")
    ppo = raw["methods"]["magail_optimal"]["ppo"]
    assert paths[f"ppo.{ppo}"] == raw["ppo"][ppo]
    assert paths["methods.magail_optimal"] == raw["methods"]["magail_optimal"]
    assert "tasks.original" in paths and "tasks" not in paths  # training sees its task only
    assert "magail" in paths and "magail" not in declared("train_run:ippo", raw, method="ippo")
    assert declared("robustness_world", raw, world="nominal")["robustness.sweeps.nominal"] is None


def test_bad_declarations_name_the_entry_and_path(config):
    with pytest.raises(ConfigError, match="no declared reads for entry point 'nope'"):
        declared("nope", config.merged)
    with pytest.raises(ConfigError, match=r"train_run:bc: path .* needs the name 'method'"):
        declared("train_run:bc", config.merged)
    with pytest.raises(ConfigError, match="names config key 'no_such'"):
        declared("train_run:bc", config.merged, method="no_such")


def test_every_script_has_an_entry_and_every_entry_a_script():
    scripts = {p.stem for p in SCRIPTS.glob("*.py")}
    entries = {e.split(":")[0] for e in READS}
    assert scripts == entries


def test_every_script_takes_its_config_through_job_config():
    for path in SCRIPTS.glob("*.py"):
        text = path.read_text()
        assert "with job_config(snakemake)" in text, path.name
        assert "snakemake.config" not in text, path.name


def test_every_scripted_rule_takes_its_reads_param():
    """Each rule's params name its script's code digest and then its reads, from the table."""
    rules = 0
    for smk in (ROOT / "workflow" / "rules").glob("*.smk"):
        text = smk.read_text()
        for match in re.finditer(r'code=script_code\("(\w+)\.py"\),\n(.*?)\n\s+\w+:', text,
                                 re.S):
            assert re.search(r"reads=(job_reads\(|lambda w: job_reads\()", match.group(2)), \
                f"{smk.name}: the rule of {match.group(1)}.py takes no reads param"
            rules += 1
    assert rules >= len(list(SCRIPTS.glob("*.py")))  # a rule (or rule loop) per script at least


def test_the_recorder_sees_leaves_entries_names_and_derived_configs(config):
    copy, paths = recording(config)
    try:
        assert copy.sim.dt == config.sim.dt  # a property reads the fields it uses
        assert copy.methods["bc"].kind == "bc"
        assert "ippo" in copy.methods
        dataclasses.replace(copy, world=copy.world)  # copying is no read
        two = with_followers(copy, 2)  # a derived config records into the same paths
        assert two.formation.followers == 2
        assert len(copy.tasks) == 3
    finally:
        reads.config_module.BUILD_HOOKS.clear()
    assert {"sim.control_period_s", "sim.physics_step_s", "methods.bc.kind", "methods.ippo",
            "formation.followers", "tasks"} <= set(paths)
    assert not any(p.startswith("world") for p in paths)
    assert undeclared(paths, ["sim", "methods", "formation"]) == ["tasks"]
    assert paths["methods.bc.kind"].endswith("test_reads.py:" + str(
        test_the_recorder_sees_leaves_entries_names_and_derived_configs.__code__.co_firstlineno
        + 4))


def _fake_job(tmp_path, declared_paths):
    from auvpaper.config import load_config

    return SimpleNamespace(config=load_config().merged, log=[str(tmp_path / "job.log")],
                           params=SimpleNamespace(reads=declared_paths), rule="fake_rule")


def test_a_job_that_reads_an_undeclared_path_fails(tmp_path, monkeypatch):
    monkeypatch.setenv(CHECK_ENV, "1")
    job = _fake_job(tmp_path, {"sim": None})
    with pytest.raises(ConfigError, match=r"rule fake_rule read config paths it does not "
                                          r"declare: world\.x_goal \(first at "):
        with job_config(job) as cfg:
            assert cfg.sim.dt > 0
            assert cfg.world.x_goal > 0
    with job_config(_fake_job(tmp_path, {"sim": None, "world": None})) as cfg:
        assert cfg.world.x_goal > 0
    assert CHECKED in (tmp_path / "job.log").read_text()
    assert not reads.config_module.BUILD_HOOKS  # nothing left recording after the job


def test_every_job_of_the_ci_run_checked_its_reads(ci_run):
    """The suite runs the pipeline with AUVPAPER_CHECK_READS=1 (tests/conftest.py): each
    job's log says it checked what it read (an undeclared read fails the run itself)."""
    logs = [p for p in (ci_run / "logs").rglob("*.log")]
    assert len(logs) > 30
    unchecked = [str(p.relative_to(ci_run)) for p in logs if CHECKED not in p.read_text()]
    assert not unchecked


def test_the_table_is_data_and_its_groups_are_checked(tmp_path):
    """Editing resources/reads.yaml changes no rule's code digest (it is no module), and a
    bad group names the table and the entry."""
    from auvpaper.pipeline.provenance import package_modules
    from auvpaper.pipeline.reads import load_table

    modules = {p.name for p in package_modules(SCRIPTS / "train_run.py")}
    assert "reads.py" in modules and not any(m.endswith(".yaml") for m in modules)
    assert load_table()["train_run:bc"][-2:] == ("bc", "experts.seeds")
    bad = tmp_path / "reads.yaml"
    bad.write_text("groups: {a: ['@b']}\nentries: {x: ['@a']}\n")
    with pytest.raises(ConfigError, match=r"reads.yaml: entry x: unknown or circular group '@b'"):
        load_table(bad)


def test_every_method_kind_has_its_training_reads_and_no_other_kind_does():
    """The kinds are declared once (auvpaper.kinds); their training jobs' reads stay data in
    reads.yaml, one entry ``train_run:{kind}`` per built-in kind."""
    from auvpaper.kinds import KINDS
    from auvpaper.pipeline.reads import READS

    per_kind = {e.split(":", 1)[1] for e in READS if e.startswith("train_run:")}
    assert per_kind == set(KINDS)


def test_the_delayed_depth_is_read_only_where_the_world_delays():
    """three_d.delay_depth reruns the jobs whose worlds delay or lose the position (the delay
    sweep, the robustness worlds) and no 3-D training or evaluation at a world that does
    neither; planar jobs read of three_d its switch alone, as before."""
    from auvpaper.config import load_config

    planar = load_config().merged
    three = load_config(ROOT / "studies" / "three_d.yaml").merged
    flipped = load_config(ROOT / "studies" / "three_d.yaml",
                          overrides={"three_d": {"delay_depth": True}}).merged
    assert [k for k in declared("train_expert", planar) if k.startswith("three_d")] == [
        "three_d.enabled"]
    for entry, names in [("train_expert", {}), ("train_run:magail", {"method": "magail_optimal"}),
                         ("evaluate_runs", {})]:
        assert declared(entry, three, **names) == declared(entry, flipped, **names), entry
        assert not reads.covers(list(declared(entry, three, **names)), "three_d.delay_depth")
        assert reads.covers(list(declared(entry, three, **names)), "three_d.bottom")
    for entry, names in [("delay_sweep", {}), ("robustness_world", {"world": "packet_loss"})]:
        assert declared(entry, three, **names) != declared(entry, flipped, **names), entry
    lossy = load_config(ROOT / "studies" / "three_d.yaml",
                        overrides={"world": {"packet_loss": 0.1}}).merged
    assert reads.covers(list(declared("train_expert", lossy)), "three_d.delay_depth")
    # a section without a key holds its other keys, not the section read whole
    assert reads.covers(["a!b"], "a.c.d") and not reads.covers(["a!b"], "a.b")
    assert not reads.covers(["a!b"], "a") and not reads.covers(["a!b"], "ab.c")

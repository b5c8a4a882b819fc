"""Generated layouts: reproducible per seed, passable, redrawn when not; the obstacles argument;
bad config refused; the evaluation, tables, answer and figures on tiny sizes; the rules."""

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

from auvpaper.config import ConfigError, deep_merge, from_dict, load_config
from auvpaper.env.batch import FormationBatch
from auvpaper.env.equations import start_positions
from auvpaper.eval import layouts as ev
from auvpaper.pipeline.provenance import PACKAGE_DIR
from auvpaper.plots.episodes import read_examples
from auvpaper.plots.layouts import plot_layout_examples, plot_layouts
from auvpaper.rl.policy import build_policy
from auvpaper.rl.rollout import rollout_runs
from auvpaper.sim import layouts as lay
from auvpaper.sim.scenarios import task_obstacles
from conftest import CI_CONFIG, ROOT, SNAKEMAKE, Processes, background, target_on_ci_copy


def _with(config, layouts):
    return from_dict(deep_merge(config.merged, {"layouts": layouts}), source="test override")


@pytest.fixture(scope="module")
def ci():
    return load_config(CI_CONFIG)


@pytest.mark.parametrize("family", lay.FAMILIES)
def test_the_same_seed_gives_the_same_layout(ci, family):
    starts = start_positions(ci)
    value = ci.layouts.families[family].values[0]
    a, b = (lay.generate(ci, family, value, 0, starts) for _ in range(2))
    assert np.array_equal(a.obstacles, b.obstacles) and a.seed == b.seed
    other = lay.generate(ci, family, value, 1, starts)
    assert not np.array_equal(a.obstacles, other.obstacles) and other.seed != a.seed
    reseeded = lay.generate(_with(ci, {"seed": ci.layouts.seed + 1}), family, value, 0, starts)
    assert not np.array_equal(a.obstacles, reseeded.obstacles)


def test_a_failing_draw_is_redrawn_from_the_same_stream(ci, monkeypatch):
    starts = start_positions(ci)
    family, value = "forest", 4.0
    rng = lay.layout_rng(ci.layouts.seed, family, value, 0)
    fam = ci.layouts.families[family]
    first, second = (lay.DRAW[family](ci, fam, value, rng)[0] for _ in range(2))
    calls = []

    def refuse_the_first(config, obstacles, starts):
        calls.append(obstacles)
        return len(calls) > 1

    monkeypatch.setattr(lay, "passable", refuse_the_first)
    layout = lay.generate(ci, family, value, 0, starts)
    assert layout.draws == 2
    assert np.array_equal(calls[0], first) and np.array_equal(layout.obstacles, second)


def test_every_generated_layout_is_passable(ci):
    starts = start_positions(ci)
    for family in ci.layouts.families:
        for layout in lay.family_layouts(ci, family, starts):
            assert lay.start_clear(layout.obstacles, starts, ci.layouts.start_clearance)
            assert lay.has_channel(ci, layout.obstacles, starts), (family, layout.value)
            assert layout.obstacles.shape[1] == 3 and (layout.obstacles[:, 2] > 0).all()
            (x0, x1) = ci.layouts.region_x
            assert ((layout.obstacles[:, 0] >= x0 - 25) & (layout.obstacles[:, 0] <= x1)).all()


def test_the_check_sees_a_closed_wall_a_narrow_gap_and_a_blocked_start(ci):
    starts = start_positions(ci)
    c = ci.layouts
    closed = np.array([[80.0, y, c.cylinder_radius]
                       for y in np.arange(-31.5, 32.0, c.wall_spacing)])
    assert not lay.has_channel(ci, closed, starts)
    need = 2 * ci.termination.obstacle_min + lay.channel_width(ci)
    for gap, ok in ((need + 0.3, True), (need - 0.3, False)):
        half = gap / 2 + c.cylinder_radius
        wall = np.array([[80.0, y, c.cylinder_radius]
                         for y in [*(half + np.arange(0, 32, c.wall_spacing)),
                                   *(-half - np.arange(0, 32, c.wall_spacing))]])
        assert lay.has_channel(ci, wall, starts) == ok, gap
    near_follower = np.array([[starts[1, 0] + 5.0, 0.0, 1.0]])
    assert not lay.start_clear(near_follower, starts, c.start_clearance)
    assert not lay.passable(ci, near_follower, starts)
    assert lay.passable(ci, np.zeros((0, 3)), starts)


def test_the_dense_closure_family_at_the_task_radius_is_the_task(config):
    exact = _with(config, {"families": {"dense_closure": {"shift": 0.0}}})
    layout = lay.generate(exact, "dense_closure", 20.0, 0, start_positions(exact))
    task = task_obstacles(config, "dense_closure")
    order = np.lexsort(task.T[:2])
    assert np.allclose(layout.obstacles[np.lexsort(layout.obstacles.T[:2])], task[order])
    ring = config.tasks["dense_closure"].rings[0]  # the layout's ring, as placed, is the task's
    assert (layout.ring.centre, layout.ring.radius, set(layout.ring.open_slots), layout.rotation
            ) == (ring.centre, ring.radius, set(ring.open_slots), 0.0)
    assert lay.generate(config, "forest", 4.0, 0, start_positions(config)).ring is None
    # an even number of open slots is centred on the route by a half-slot rotation
    rotation, open_slots = lay.ring_slots(32, 2)
    assert rotation == pytest.approx(np.pi / 32) and open_slots == [0, 15, 16, 31]
    assert lay.opening_width(config, "dense_closure", 20.0) == pytest.approx(
        40 * np.sin(4 * np.pi / 32) - 3.0 - 4.0)


@pytest.mark.parametrize("layouts, match", [
    ({"families": {"maze": {"values": [1.0]}}}, "unknown key.*'maze'.*layouts.families"),
    ({"per_level": 0}, "layouts.per_level"),
    ({"families": {"forest": {"values": ["dense"]}}}, "layouts.families.forest.values"),
    ({"families": {"slalom": {"walls": 2.5}}}, "layouts.families.slalom.walls"),
    ({"families": {"forest": {"values": [3.0, 1.0]}}}, "layouts.families.forest.values.*increase"),
    ({"families": {"wall": {"values": [5.0, 8.0]}}}, "layouts.families.wall.values.*opening"),
    ({"families": {"dense_closure": {"values": [11.0, 20.0]}}},
     "layouts.families.dense_closure.values.*opening"),
    ({"families": {"dense_closure": {"task": "original"}}},
     "layouts.families.dense_closure.task.*not a task with a ring"),
    ({"families": {"slalom": {"values": [0.0, 18.0]}}}, "layouts.families.slalom.values"),
    ({"region_x": [5.0, 140.0]}, "layouts.region_x"),
    ({"corridor": 40.0}, "layouts.corridor"),
    ({"wall_spacing": 12.0}, "layouts.wall_spacing"),
])
def test_a_bad_layouts_section_is_refused_naming_the_key(config, layouts, match):
    with pytest.raises(ConfigError, match=match):  # building the config checks it whole
        _with(config, layouts)


def test_a_level_that_never_passes_is_an_error(config):
    crowded = _with(config, {"families": {"forest": {"values": [300.0]}}, "max_draws": 2})
    with pytest.raises(ConfigError, match=r"layouts.families.forest.values: level 300.0 .* 2 "):
        lay.generate(crowded, "forest", 300.0, 0, start_positions(crowded))
    with pytest.raises(ValueError, match="unknown layout family 'maze'"):
        lay.generate(config, "maze", 1.0, 0, start_positions(config))


def test_the_obstacles_argument_replaces_the_task_layout(config):
    obstacles = task_obstacles(config, "continuous")
    a = FormationBatch(4, task="continuous", config=config)
    b = FormationBatch(4, task="original", config=config, obstacles=obstacles)
    assert np.array_equal(a.obstacles, b.obstacles)
    outs = [env.reset(seed=3) for env in (a, b)]
    assert np.array_equal(outs[0].obs, outs[1].obs)
    for bad in (np.zeros((3, 2)), np.zeros(3), [[1.0, 2.0, -1.0]], [[np.nan, 0.0, 1.0]]):
        with pytest.raises(ValueError, match="obstacles argument"):
            FormationBatch(2, config=config, obstacles=bad)
    model = build_policy(config, generator=torch.Generator().manual_seed(0))
    by_task = rollout_runs(config, model, 1, 2, 5, True, task="continuous", record=True)[0]
    by_array = rollout_runs(config, model, 1, 2, 5, True, record=True, obstacles=obstacles)[0]
    assert [e.reasons for e in by_task] == [e.reasons for e in by_array]
    assert np.array_equal(by_task[0].trace["position"], by_array[0].trace["position"])


def test_the_crossing_of_43_percent():
    radii = np.array([14.0, 16.0, 18.0, 20.0])  # dense closure: smaller is harder
    x = ev.crossing(radii, np.array([0.2, 0.4, 0.8, 0.9]), "dense_closure", 0.43)
    assert x == pytest.approx(18.0 - (0.8 - 0.43) / (0.8 - 0.4) * 2.0)
    assert ev.crossing(radii, np.array([0.5, 0.6, 0.8, 0.9]), "dense_closure", 0.43) is None
    assert ev.crossing(radii, np.array([0.1, 0.2, 0.3, 0.4]), "dense_closure", 0.43) == 20.0
    density = np.array([1.0, 2.0, 3.0])  # forest: larger is harder
    assert ev.crossing(density, np.array([0.9, 0.5, 0.3]), "forest", 0.43) == pytest.approx(
        2.0 + (0.5 - 0.43) / 0.2)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """Two methods x two seeds of untrained policies on every family at two levels, one layout
    per level and one episode per layout and run."""
    out = tmp_path_factory.mktemp("layouts")
    config = _with(load_config(CI_CONFIG), {"per_level": 1})
    roles = config.roles
    policies = {(m, s): build_policy(config, generator=torch.Generator().manual_seed(10 * k + s))
                for k, m in enumerate((roles.imitation_optimal, roles.baseline)) for s in (1, 2)}
    rows = pd.concat([ev.evaluate_family(config, f, policies, examples=out / f"{f}.h5")
                      for f in config.layouts.families], ignore_index=True)
    return config, rows, out


def test_the_evaluation_keeps_a_row_per_run_and_layout(tiny):
    config, rows, out = tiny
    assert len(rows) == 4 * 4 * 2  # families x runs x levels (one layout each)
    assert set(rows.family) == set(lay.FAMILIES) and (rows.episodes == 1).all()
    assert rows.success_rate.between(0, 1).all() and (rows.draws >= 1).all()
    ok = rows[rows.success_rate > 0]
    assert (ok.path_length_leader > 100).all()  # a success covers the route
    examples = read_examples(out / "wall.h5")
    levels = {label["value"] for label, _, _ in examples}
    assert levels == {8.0, 16.0}  # the middle and the hardest of two levels
    assert {label["method"] for label, _, _ in examples} == {config.roles.imitation_optimal,
                                                             config.roles.baseline}
    label = examples[0][0]
    again = lay.generate(config, "wall", label["value"], label["index"], start_positions(config))
    assert np.allclose(again.obstacles, label["obstacles"])  # reproducible from its label


def test_tables_answer_and_figures(tiny, tmp_path):
    config, rows, out = tiny
    families = list(config.layouts.families)
    outputs = {f: tmp_path / f"{f}.csv" for f in families}
    res = ev.write_tables(config, rows, outputs, tmp_path / "degradation.csv",
                          tmp_path / "answer.csv", tmp_path / "answer.md", tmp_path / "routes.csv")
    table = res["table"]
    routes = pd.read_csv(tmp_path / "routes.csv")  # the ring family's only, every run's leader
    assert set(routes.family) == {"dense_closure"} and len(routes) == 2 * 2  # methods x levels
    shares = routes[[f"route_{r}" for r in ("through", "around", "failed", "other")]]
    assert np.allclose(shares.sum(axis=1), 1.0) and (routes.seeds == 2).all()
    assert "through / around" in (tmp_path / "answer.md").read_text()
    assert len(table) == 4 * 2 * 2  # families x methods x levels
    assert (table.seeds == 2).all() and table.success_rate_low.notna().all()
    wall = pd.read_csv(outputs["wall"])
    assert wall.opening_width_m.tolist() == pytest.approx([4.0, 12.0] * 2)
    assert pd.read_csv(outputs["forest"]).opening_width_m.isna().all()
    d = res["degradation"]
    assert set(d.family) == set(families) and set(d.method_b) == {config.roles.baseline}
    assert d.verdict.isin({"inconclusive", f"{config.roles.imitation_optimal} degrades less",
                           f"{config.roles.baseline} degrades less"}).all()
    assert {"path_a_minus_b", "path_verdict", "route_a_minus_b", "route_verdict"} <= set(d)
    answer = pd.read_csv(tmp_path / "answer.csv")
    assert set(answer.method) == {config.roles.baseline, config.roles.imitation_optimal}
    text = (tmp_path / "answer.md").read_text()
    assert "43 %" in text and "| ippo | 20 |" in text
    plot_layouts({f: table[table.family == f] for f in families}, tmp_path / "layouts.png")
    examples = [e for f in families for e in read_examples(out / f"{f}.h5")]
    plot_layout_examples(config, examples, [config.roles.imitation_optimal,
                                            config.roles.baseline], tmp_path / "examples.png")
    for name in ("layouts.png", "examples.png"):
        assert (tmp_path / name).stat().st_size > 10_000


def test_the_layouts_are_a_target_of_their_own_and_part_of_the_default_one():
    def dry(*target):
        proc = subprocess.run([*SNAKEMAKE, "-n", "--forceall", "--cores", "2", *target,
                               "--configfile", "tests/config-ci.yaml"], cwd=ROOT,
                              capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-3000:]
        return proc.stdout
    listed = dry("layouts")
    assert listed.count("rule layout_family:") == 4
    for rule in ("layout_tables", "fig_layouts"):
        assert f"rule {rule}:" in listed, rule
    assert dry().count("rule layout_family:") == 4


# ------------------------------------------------------------------ the pipeline's layouts target


@background("layouts_run")
def run_layouts(folder: Path, procs: Processes, earlier: dict) -> Path:
    """`snakemake layouts` in a copy of the finished CI run (its final policies reused): the
    layouts are part of the default target, so it runs no job, and it starts beside the other
    scenarios."""
    return target_on_ci_copy("layouts", folder, procs, earlier["ci_run"].result())


@pytest.fixture(scope="session")
def layouts_run(_background):
    return _background["layouts_run"].result()


def test_the_layouts_target_writes_its_tables_answer_and_figures(ci_run, layouts_run):
    config = load_config(CI_CONFIG)
    out = layouts_run / "results/layouts"
    finals = {(p.parts[-3], int(p.parts[-2][4:])) for p in
              (q.relative_to(ci_run) for q in ci_run.glob("results/runs/*/seed*/final.pt"))}
    for family in config.layouts.families:
        rows = pd.read_csv(out / "rows" / f"{family}.csv")
        assert len(rows) == 7 * 2 * 2 * 2  # methods (6 + the plug-in) x seeds x levels x layouts
        assert set(zip(rows.method, rows.seed, strict=True)) == finals  # the CI run's policies
        assert len(pd.read_csv(out / f"{family}.csv")) == 7 * 2  # methods x levels
    assert "43 %" in (out / "answer.md").read_text()
    assert set(pd.read_csv(out / "degradation.csv").family) == set(config.layouts.families)
    for figure in ("layouts.png", "layouts_examples.png"):
        assert (layouts_run / "figures" / figure).stat().st_size > 10_000


def test_a_plotting_edit_reruns_only_the_layouts_figures(ci_run, layouts_run, tmp_path):
    """The layouts rules carry their code param: editing plots/layouts.py reruns fig_layouts
    and nothing else of the target (``ci_run``: the scenario's input, started first)."""
    src = tmp_path / "src"
    shutil.copytree(PACKAGE_DIR, src / "auvpaper", ignore=shutil.ignore_patterns("__pycache__"))
    path = src / "auvpaper" / "plots" / "layouts.py"
    path.write_text(path.read_text() + "\n_EDITED = True\n")
    proc = subprocess.run([*SNAKEMAKE, "-n", "--cores", "2", "layouts", "--configfile",
                           "tests/config-ci.yaml"], cwd=layouts_run,
                          env={**os.environ, "PYTHONPATH": str(src)}, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rerun = {line.split()[1].rstrip(":") for line in proc.stdout.splitlines()
             if line.startswith(("rule ", "localrule "))}
    assert rerun == {"fig_layouts", "layouts"}, rerun


def test_the_loader_refuses_a_config_file_with_a_bad_layouts_section(tmp_path):
    """What the command line and the environments load is checked whole (from_dict), not only
    what the workflow checks."""
    path = tmp_path / "bad.yaml"
    path.write_text("layouts:\n  families:\n    wall:\n      values: [5.0, 8.0]\n")
    with pytest.raises(ConfigError, match=rf"{path}: config key layouts.families.wall.values"):
        load_config(path)


def test_a_world_only_is_not_checked_against_the_studies_it_does_not_run(config):
    """A mechanism level's larger failure distance narrows the wall family's openings below
    the channel: refused as a study's config, built as a world derived from a checked study."""
    data = deep_merge(config.merged, {"termination": {"obstacle_min": 3.0}})
    with pytest.raises(ConfigError, match="layouts.families.wall.values"):
        from_dict(data)
    assert from_dict(data, study=False).termination.obstacle_min == 3.0

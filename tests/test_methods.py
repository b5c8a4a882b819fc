"""Method plug-ins (auvpaper.rl.methods, docs/methods.md): found by import path or file, their
run folders checked against the contract, and refused by name when they break it."""

import textwrap

import pandas as pd
import pytest

from auvpaper.config import ConfigError, from_dict
from auvpaper.config_schema import deep_merge
from auvpaper.pipeline.provenance import plugin_source
from auvpaper.rl.methods import RunContractError, check_run, resolve_plugin
from auvpaper.rl.policy import load_policy
from auvpaper.rl.runs import run_group
from conftest import ROOT

PLUGIN = '''
import pandas as pd
import torch
from auvpaper.rl.methods import write_run
from auvpaper.rl.policy import build_policy
from auvpaper.rl.train import curve_columns


def train(t):
    curves = []
    for seed, out in zip(t.seeds, t.out_dirs):
        model = build_policy(t.config, generator=torch.Generator().manual_seed(seed))
        score = [float(t.spec.options["score"])] * len(t.config.agents)
        rows = [[t.method, seed, 1, 10, 0.1, *score, 10, False]]
        curve = pd.DataFrame(rows, columns=curve_columns(t.config.agents))
        if t.spec.options.get("write", True):
            write_run(t.config, out, model, curve, t.method, seed)
        else:  # a broken trainer: the curve only
            out.mkdir(parents=True, exist_ok=True)
            curve.to_csv(out / "curve.csv", index=False)
        curves.append(curve)
    return curves
'''


def plugin_config(config, kind, **options):
    methods = {"mine": {"kind": kind, "options": {"score": 7.0, **options}}}
    return from_dict(deep_merge(config.merged, {"methods": methods}), study=False)


@pytest.fixture
def plugin_file(tmp_path, monkeypatch):
    (tmp_path / "myplugin.py").write_text(textwrap.dedent(PLUGIN))
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    return tmp_path / "myplugin.py"


@pytest.mark.parametrize("kind", ["myplugin.py:train", "myplugin:train"])
def test_a_plug_in_is_found_by_file_or_import_path_and_writes_the_contract(config, plugin_file,
                                                                          tmp_path, kind):
    cfg = plugin_config(config, kind)
    out = [tmp_path / "runs" / f"seed{s}" for s in (1, 2)]
    curves = run_group(cfg, "mine", [1, 2], out)
    assert [c.seed.iloc[0] for c in curves] == [1, 2]
    assert pd.read_csv(out[1] / "curve.csv").return_leader.iloc[0] == 7.0
    load_policy(cfg, out[0] / "final.pt")  # evaluation loads it like any run's
    assert plugin_source(kind).resolve() == plugin_file.resolve()


def test_a_trainer_that_writes_no_final_policy_is_refused_by_name(config, plugin_file, tmp_path):
    cfg = plugin_config(config, "myplugin.py:train", write=False)
    with pytest.raises(RunContractError, match=r"method 'mine' wrote no .*final\.pt"):
        run_group(cfg, "mine", [1], [tmp_path / "runs" / "seed1"])


def test_a_curve_without_the_contracts_columns_is_refused(config, plugin_file, tmp_path):
    cfg = plugin_config(config, "myplugin.py:train")
    run_group(cfg, "mine", [1], [tmp_path / "r"])
    pd.read_csv(tmp_path / "r/curve.csv").drop(columns="return_leader").to_csv(
        tmp_path / "r/curve.csv", index=False)
    with pytest.raises(RunContractError, match="mine.*return_leader"):
        check_run(cfg, "mine", tmp_path / "r")


@pytest.mark.parametrize("kind, message", [
    ("nosuch.py:train", "plug-in file 'nosuch.py' does not exist"),
    ("myplugin.py:fit", "has no function 'fit'"),
    ("no_such_module_here:train", "cannot import plug-in"),
])
def test_a_bad_plug_in_is_an_error_naming_the_key(config, plugin_file, kind, message):
    with pytest.raises(ConfigError, match=f"methods.mine.kind.*{message}"):
        resolve_plugin(kind, "methods.mine.kind")


def test_a_plug_in_registers_its_kind_as_the_built_ins_do(config, plugin_file, monkeypatch):
    """A ``KIND`` beside the trainer is the registry's entry (named as the config names it): the
    schema asks for what it needs, the rules read its priority."""
    from auvpaper.kinds import kind_of

    plugin_file.write_text(plugin_file.read_text() + textwrap.dedent('''
        from auvpaper.kinds import Kind
        KIND = Kind("mine", "plugin", needs=("demos",), imitation=True, priority=5)
    '''))
    kind = kind_of("myplugin.py:train")
    assert (kind.name, kind.trainer, kind.needs, kind.priority) == (
        "myplugin.py:train", "plugin", ("demos",), 5)
    with pytest.raises(ConfigError, match="methods.mine.*demos"):
        plugin_config(config, "myplugin.py:train")


def test_the_example_plug_in_declares_its_kind_and_nothing_else_names_it(monkeypatch):
    from auvpaper.kinds import kind_of

    monkeypatch.chdir(ROOT)
    kind = kind_of("examples/bc_share.py:train")
    assert kind.needs == ("demos",) and kind.imitation and kind.trainer == "plugin"


def test_a_kind_that_is_neither_built_in_nor_a_plug_in_is_refused_by_the_schema(config):
    with pytest.raises(ConfigError, match="methods.mine.kind"):
        plugin_config(config, "sac")


def test_a_plug_ins_kind_is_read_without_importing_it(config, plugin_file):
    """A config is checked in jobs that must not load torch: the declaration is read from the
    source; a KIND that is not Kind(...) of literals is an error naming the file."""
    import sys

    from auvpaper.kinds import kind_of

    plugin_file.write_text("import no_such_module\nfrom auvpaper.kinds import Kind\n"
                           "KIND = Kind('x', 'plugin', needs=('demos',))\n")
    assert kind_of("myplugin.py:train").needs == ("demos",)
    assert "no_such_module" not in sys.modules
    plugin_file.write_text("NEEDS = ('demos',)\nKIND = Kind('x', 'plugin', needs=NEEDS)\n")
    with pytest.raises(ConfigError, match="myplugin.py: KIND must be Kind"):
        kind_of("myplugin.py:train")

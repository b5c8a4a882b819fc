"""Training runs of a named method: what run_group and train_outputs refuse before any training
starts."""

import pytest

from auvpaper.config import ConfigError, load_config
from auvpaper.pipeline.study import demos_path, run_dir
from auvpaper.rl.runs import run_group, train_outputs
from conftest import CI_CONFIG


@pytest.fixture(scope="module")
def ci_config():
    return load_config(CI_CONFIG)


@pytest.mark.parametrize("kind", ["magail", "bc"])
def test_a_method_that_imitates_needs_demonstrations(ci_config, tmp_path, kind):
    method = next(name for name, m in ci_config.methods.items() if m.kind == kind)
    with pytest.raises(ConfigError, match=f"method {method!r} \\(kind {kind}\\) needs demonstr"):
        run_group(ci_config, method, [1], [tmp_path / "seed1"])


def test_an_unknown_method_is_named(ci_config, tmp_path):
    with pytest.raises(ConfigError, match="unknown method 'nope'"):
        run_group(ci_config, "nope", [1], [tmp_path / "seed1"])


def test_each_seed_takes_its_own_replicates_demonstrations_from_the_inputs(ci_config, tmp_path):
    curves = [tmp_path / run_dir("magail_optimal", 3) / "curve.csv"]  # seed 3 imitates e1
    only_e0 = [f"results/variants/v/{demos_path(0, 'optimal')}"]
    with pytest.raises(ValueError, match="hold 0 files named results/demos/e1/optimal.h5"):
        train_outputs(ci_config, "magail_optimal", curves, only_e0)

"""The study's layout (auvpaper.pipeline.study): the folders rules write and scripts find among
inputs."""

import pytest

from auvpaper.pipeline.study import eval_dir, run_dir, run_of, run_seed, study_input


def test_run_and_evaluation_folders_name_method_and_seed():
    assert run_dir("magail_optimal", 3) == "results/runs/magail_optimal/seed3"
    assert eval_dir("bc", 2) == "results/eval/bc/seed2"
    assert eval_dir("expert", 1) == "results/eval/expert/e1"
    assert run_dir("bc", "{seed}") == "results/runs/bc/seed{seed}"  # a wildcard, for rules
    assert run_seed(eval_dir("bc", 7)) == 7 == run_seed(run_dir("bc", 7))


def test_a_run_file_tells_its_method_and_seed_with_or_without_a_variant_prefix():
    assert run_of(f"{run_dir('ippo', 4)}/final.pt") == ("ippo", 4)
    assert run_of(f"results/variants/tidal/{run_dir('bc', 10)}/final.pt") == ("bc", 10)
    with pytest.raises(ValueError, match="not a file in a run folder"):
        run_of(f"{eval_dir('bc', 2)}/metrics.csv")
    with pytest.raises(ValueError, match="not a run folder named seed"):
        run_of("results/runs/bc/final.pt")


def test_a_study_file_is_found_among_inputs_not_built():
    inputs = ["results/variants/tidal/results/demos/e1/optimal.h5",
              "results/variants/tidal/results/demos/e2/optimal.h5"]
    assert study_input(inputs, "results/demos/e2/optimal.h5") == inputs[1]
    with pytest.raises(ValueError, match="hold 0 files"):
        study_input(inputs, "results/demos/e3/optimal.h5")

"""The study's layout: which expert replicate an imitation run learns from, and where files live.

Each imitation run (MAGAIL, BC) of seed ``s`` learns from expert replicate
``expert_seeds[s % len(expert_seeds)]`` (round-robin over the seeds: with seeds 1-10 and three
replicates, every half of the seeds sees every replicate). IPPO runs use no expert.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from auvpaper.kinds import kind_of

if TYPE_CHECKING:
    from auvpaper.config import Config



def expert_of(seed: int, expert_seeds: Sequence[int]) -> int:
    """The expert replicate (an ``experts.seeds`` value) that run ``seed`` imitates."""
    if not expert_seeds:
        raise ValueError("experts.seeds is empty: no expert replicate to assign")
    return int(expert_seeds[seed % len(expert_seeds)])


def run_expert(config: Config, method: str, seed: int) -> int | None:
    """The expert replicate run (method, seed) learns from; None for a method of a kind that
    learns from no expert (IPPO, a plug-in that asks for no ``demos``)."""
    spec = config.methods[method]
    if not kind_of(spec.kind).imitation and not spec.demos:
        return None
    return expert_of(seed, config.experts.seeds)


def run_replicates(config: Config, method: str, seeds) -> np.ndarray:
    """The expert replicate of each run (``method``, seed) as floats, NaN for a method that
    learns from no expert: the units of the intervals (``auvpaper.eval.stats``)."""
    experts = (run_expert(config, method, int(s)) for s in seeds)
    return np.array([np.nan if k is None else k for k in experts], dtype=float)


def expert_dir(replicate: int | str) -> str:
    """Folder of one expert replicate's training and selection outputs."""
    return f"results/experts/e{replicate}"


def run_dir(method: str, seed: int | str) -> str:
    """Folder of one training run's outputs (curve.csv, final.pt, its per-run tables); ``seed``
    may be a wildcard such as ``"{seed}"``."""
    return f"results/runs/{method}/seed{seed}"


def eval_dir(method: str, seed: int | str) -> str:
    """Folder of one evaluation's outputs (metrics.csv, a ``{task}.h5`` trace per task): run
    (method, seed), or with method ``expert`` the optimal pair of expert replicate ``seed``."""
    if method == "expert":
        return f"results/eval/expert/e{seed}"
    return f"results/eval/{method}/seed{seed}"


def demos_path(replicate: int, selection: str) -> str:
    """Demonstration file of one replicate (``selection``: optimal | suboptimal)."""
    return f"results/demos/e{replicate}/{selection}.h5"


def study_input(inputs: Sequence[str], relative: str) -> str:
    """The rule input that is the study file ``relative`` (``results/demos/e0/optimal.h5``):
    a study variant's paths carry a prefix (``results/variants/{name}/``), so scripts find
    their files among their inputs instead of building the path."""
    found = [f for f in inputs if f == relative or str(f).endswith(f"/{relative}")]
    if len(found) != 1:
        raise ValueError(f"rule inputs {list(inputs)} hold {len(found)} files named {relative}, "
                         "not one")
    return str(found[0])


def run_seed(folder: str | Path) -> int:
    """The seed of a run or evaluation folder (``run_dir``, ``eval_dir``: ``.../seed{s}``; rules
    pass seeds this way, not as params, so regrouping seeds into jobs is no rerun trigger)."""
    name = Path(folder).name
    if not name.startswith("seed") or not name[4:].isdigit():
        raise ValueError(f"{folder}: not a run folder named seed<N>")
    return int(name[4:])


def run_of(path: str | Path) -> tuple[str, int]:
    """The (method, seed) of a file in a run folder (``run_dir``; a variant's prefix allowed),
    e.g. an input final.pt, so a script learns whose policy it loads from its inputs."""
    folder = Path(path).parent
    method, seed = folder.parent.name, run_seed(folder)
    if not folder.as_posix().endswith(run_dir(method, seed)):
        raise ValueError(f"{path}: not a file in a run folder {run_dir('<method>', '<s>')}")
    return method, seed


def replicate_of_dir(train_dir: str | Path) -> int:
    """The replicate k of an expert training folder ``results/experts/e{k}/train``."""
    name = Path(train_dir).parent.name
    if not name.startswith("e") or not name[1:].isdigit():
        raise ValueError(f"{train_dir}: not an expert training folder results/experts/e<k>/train")
    return int(name[1:])

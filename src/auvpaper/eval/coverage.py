"""How often the study's intervals cover the truth at a design (``auvpaper coverage``).

Simulated studies of K experts with n seeds each (seed j of expert k: value = expert effect
N(0, between) + seed effect N(0, within)); for success rates the same effects on the logit scale
around ``rate`` and ``episodes`` binomial episodes per run. Each study's interval comes from
:mod:`auvpaper.eval.stats`, exactly as the claims and Table 3 call it; coverage is the share of
studies whose interval holds the population value (the mean or IQM of the runs' distribution),
with its Monte Carlo standard error. ``paired``: two methods share each run's expert and seed
effects and add their own noise N(0, within); the paired and the unpaired interval of their
difference (true value 0) are both reported. ``improvement``: the probability of improvement of
method A (its runs shifted by ``shift``) over method B, paired as above or with independent
runs; its truth is the population's P(X_A > X_B) for runs of different experts (the study's
design at one seed per expert compares exactly those).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import scipy.stats

from auvpaper.config import Bootstrap
from auvpaper.eval.stats import difference, estimate, iqm, probability_of_improvement

KINDS = ("mean", "success", "improvement")


@dataclass(frozen=True)
class Design:
    """A simulated study's design and spreads (see the module docstring)."""

    experts: int = 10
    seeds_per_expert: int = 1
    runs: int = 0  # imitation runs, run s from expert s mod K (0: experts x seeds_per_expert)
    between: float = 1.0
    within: float = 1.0
    kind: str = "mean"
    statistic: str = "mean"
    rate: float = 0.97
    episodes: int = 100
    paired: bool = False
    shift: float = 0.0  # kind improvement: method A's runs minus method B's, in the spreads' unit
    studies: int = 800
    confidence: float = 0.95
    seed: int = 0

    def check(self) -> None:
        """Refuse a design that cannot be simulated, naming the option and its value."""
        rules = [("experts", self.experts >= 1), ("seeds_per_expert", self.seeds_per_expert >= 1),
                 ("runs", self.runs >= 0),
                 ("between", self.between >= 0), ("within", self.within >= 0),
                 ("kind", self.kind in KINDS), ("statistic", self.statistic in ("mean", "iqm")),
                 ("rate", 0 < self.rate < 1), ("episodes", self.episodes >= 1),
                 ("shift", np.isfinite(self.shift)),
                 ("studies", self.studies >= 1), ("confidence", 0 < self.confidence < 1)]
        for name, ok in rules:
            if not ok:
                raise ValueError(f"coverage: --{name.replace('_', '-')} = "
                                 f"{getattr(self, name)!r} is out of range")
        if self.size < 2:
            raise ValueError("coverage: --experts x --seeds-per-expert must be at least 2 runs "
                             "(one run has no interval)")

    @property
    def size(self) -> int:
        """Imitation runs per simulated study."""
        return self.runs or self.experts * self.seeds_per_expert

    @property
    def groups(self) -> np.ndarray:
        """The expert of each run, as the study assigns them (``pipeline.study.expert_of``)."""
        if self.runs:
            return np.arange(1, self.runs + 1) % self.experts
        return np.repeat(np.arange(self.experts), self.seeds_per_expert)


def config_design(config, **options) -> Design:
    """The design of ``config``: its imitation runs (runs.seeds) over K = len(experts.seeds)
    experts as the study assigns them, the evaluation's episodes and the claims' confidence;
    ``options`` override (None: keep). ``seeds_per_expert`` makes a balanced K x n design."""
    given = {key: v for key, v in options.items() if v is not None}
    base = {"experts": len(config.experts.seeds), "runs": len(config.runs.seeds),
            "episodes": config.evaluation.episodes,
            "confidence": config.claims.bootstrap.confidence}
    if "seeds_per_expert" in given:
        base["runs"] = 0
    return Design(**(base | given))


def _values(d: Design, rng: np.random.Generator, size: int) -> np.ndarray:
    """(size, runs) run values: each run's expert effect plus its seed effect."""
    b = rng.normal(0.0, d.between, (size, d.experts))[:, d.groups]
    return b + rng.normal(0.0, d.within, (size, d.size))


def _rates(d: Design, rng: np.random.Generator, effects: np.ndarray) -> np.ndarray:
    p = 1.0 / (1.0 + np.exp(-(np.log(d.rate / (1 - d.rate)) + effects)))
    return rng.binomial(d.episodes, p) / d.episodes


def truth(d: Design) -> float:
    """The population value the intervals aim at: 0 for the spreads' mean and IQM (symmetric);
    for success rates the mean (or IQM) of the runs' observed rates, from 400,000 runs."""
    if d.kind == "improvement":
        # X_A - X_B for runs of two experts: both expert effects, both seed effects, and (paired)
        # each side's own noise on top of the shared seed effect
        sd = np.sqrt(2 * d.between**2 + (4 if d.paired else 2) * d.within**2)
        return float(scipy.stats.norm.cdf(d.shift / sd)) if sd > 0 else float(d.shift > 0)
    if d.kind == "mean" or d.paired:
        return 0.0
    rng = np.random.default_rng(12345)
    effects = rng.normal(0, d.between, 400_000) + rng.normal(0, d.within, 400_000)
    r = _rates(d, rng, effects)
    return float(r.mean() if d.statistic == "mean" else iqm(r))


def simulate(d: Design) -> dict:
    """Coverage and mean width of the study's intervals at design ``d`` (a dict, JSON-ready)."""
    d.check()
    rng = np.random.default_rng(d.seed)
    settings = Bootstrap(resamples=200, seed=0, confidence=d.confidence)
    groups = d.groups
    seeds = np.arange(groups.size)
    target = truth(d)
    episodes = d.episodes if d.kind == "success" else None
    hits = {"interval": 0, "unpaired": 0}
    widths = {"interval": 0.0, "unpaired": 0.0}
    values = _values(d, rng, d.studies)
    if d.paired:
        other = values + rng.normal(0.0, d.within, values.shape)
        values = values + rng.normal(0.0, d.within, values.shape)
    elif d.kind == "improvement":
        other = _values(d, rng, d.studies)
    for i in range(d.studies):
        v = _rates(d, rng, values[i]) if d.kind == "success" else values[i]
        if d.kind == "improvement":
            pairs = seeds if d.paired else None
            found = {"interval": probability_of_improvement(v + d.shift, other[i], settings,
                                                            groups, groups, pairs, pairs)}
        elif d.paired:
            w = other[i] if d.kind == "mean" else _rates(d, rng, other[i])
            found = {"interval": difference(v, w, settings, d.statistic, groups, groups,
                                            seeds, seeds, episodes),
                     "unpaired": difference(v, w, settings, d.statistic, groups, groups,
                                            episodes=episodes)}
        else:
            found = {"interval": estimate(v, settings, d.statistic, groups, episodes)}
        for name, e in found.items():
            hits[name] += bool(e.low <= target <= e.high)
            widths[name] += e.high - e.low
    out = {**asdict(d), "truth": target}
    both = d.paired and d.kind != "improvement"
    for name in (("interval", "unpaired") if both else ("interval",)):
        c = hits[name] / d.studies
        prefix = "" if name == "interval" else "unpaired_"
        out[f"{prefix}coverage"] = c
        out[f"{prefix}mc_error"] = float(np.sqrt(max(c * (1 - c), 1e-12) / d.studies))
        out[f"{prefix}width"] = widths[name] / d.studies
    return out


def format_result(r: dict) -> str:
    """A few lines a reader takes in at a glance."""
    what = f"{r['kind']}, {r['statistic']}" + (f" (rate {r['rate']:g}, {r['episodes']} "
                                               "episodes per run)" if r["kind"] == "success"
                                               else "")
    if r["kind"] == "improvement":
        what = (f"probability of improvement at shift {r['shift']:g} (true "
                f"{r['truth']:.3f}), {'paired' if r['paired'] else 'independent'} runs")
    runs = (f"{r['runs']} runs over {r['experts']} experts" if r["runs"] else
            f"{r['experts']} experts x {r['seeds_per_expert']} seeds")
    lines = [f"design: {runs}, between sd "
             f"{r['between']:g}, within sd {r['within']:g}; {what}; {r['studies']} studies",
             f"{'paired difference' if r['paired'] and r['kind'] != 'improvement' else 'interval'}"
             ": coverage "
             f"{r['coverage']:.3f} (+- {r['mc_error']:.3f}) of {r['confidence']:.0%}, "
             f"mean width {r['width']:.4g}"]
    if "unpaired_coverage" in r:
        lines.append(f"unpaired difference: coverage {r['unpaired_coverage']:.3f} "
                     f"(+- {r['unpaired_mc_error']:.3f}), mean width {r['unpaired_width']:.4g}")
    return "\n".join(lines)

"""``auvpaper bench kernels``: each compiled training kernel's product rate against this CPU's
best fp32 product rate at the same shapes, and its share of a training run.

A short training group runs with every kernel of ``auvpaper.rl.kernels`` that does matrix
products wrapped by a timer. From each call's arguments (the stacked layers' sizes, the rows,
the steps) the wrapper lists the kernel's products, forward and backward, as (m, k, n) shapes.
Afterwards each distinct shape is timed alone, one thread, in NumPy (OpenBLAS, the library the
kernels call) and torch, both operand layouts the kernels use, and the fastest is the CPU's best
rate at that shape. A kernel's ratio is the time its products would take at those best rates
over the time it took: 1.0 means the kernel is all products at the best rate; what is left is
its other work (softmax, Adam, gathers, allocations) and products slower than the best.
"""

from __future__ import annotations

import contextlib
import time
from collections import Counter, defaultdict

import numpy as np

from auvpaper._jit import learner_kernel
from auvpaper.config import Config
from auvpaper.rl import kernels

# the kernels a training run spends its product time in; name -> the products of one call
KERNELS = ("ppo_update", "discriminator_update", "sample_actions", "critic_values",
           "discriminator_logits")
BACKWARD_FLOPS = "weight gradients h.T @ g per layer, input gradients g @ W.T below the top"


def mlp_products(ws, batch: int, backward: bool) -> list[tuple[int, int, int]]:
    """The (m, k, n) products of one pass of ``batch`` rows through one MLP of stacked layers
    ``ws`` (each (nets, fan_in, fan_out)): the forward's h @ W per layer, and with
    ``backward`` the weight gradients h.T @ g (fan_in, batch, fan_out) of every layer and the
    input gradients g @ W.T (batch, fan_out, fan_in) of every layer above the first
    (``kernels._backward``)."""
    sizes = [(int(w.shape[1]), int(w.shape[2])) for w in ws]
    out = [(batch, i, o) for i, o in sizes]
    if backward:
        out += [(i, batch, o) for i, o in sizes]
        out += [(batch, o, i) for i, o in sizes[1:]]
    return out


def call_products(name: str, args: tuple) -> Counter:
    """Every product of one call of kernel ``name`` with its arguments ``args`` (the kernels'
    signatures), as a Counter of (m, k, n) shapes."""
    shapes: Counter = Counter()
    if name == "ppo_update":
        adam, _data, params, _stats = args
        steps = int(np.asarray(adam.counts).sum())  # each step: an actor and its critic
        for shape in mlp_products(adam.ws, int(params.size), backward=True):
            shapes[shape] += 2 * steps
    elif name == "discriminator_update":
        adam, data, *_ = args
        steps = int(np.asarray(adam.counts).sum())
        for shape in mlp_products(adam.ws, 2 * int(data.expert_obs.shape[2]), backward=True):
            shapes[shape] += steps
    elif name in ("sample_actions", "critic_values", "discriminator_logits"):
        ws, obs = args[0], args[3 if name == "critic_values" else 2]
        for shape in mlp_products(ws, int(obs.shape[1]), backward=False):
            shapes[shape] += int(obs.shape[0])
    else:
        raise ValueError(f"no product count for kernel {name!r}; known: {', '.join(KERNELS)}")
    return shapes


ENVIRONMENT = "environment"  # the batched environment's step and reset (no products)


@contextlib.contextmanager
def timed_kernels(names=KERNELS):
    """Within the block, every call of ``auvpaper.rl.kernels.<name>`` adds its wall time and
    its products to the yielded record: {name: {"seconds", "calls", "products"}}; the
    environment's ``step`` and ``reset_done`` add to the record's ``ENVIRONMENT`` entry."""
    from auvpaper.env.batch import FormationBatch

    record = defaultdict(lambda: {"seconds": 0.0, "calls": 0, "products": Counter(),
                                  "last": None, "steps": 0})
    patched = [(kernels, name, getattr(kernels, name), name) for name in names]
    patched += [(FormationBatch, method, getattr(FormationBatch, method), ENVIRONMENT)
                for method in ("step", "reset_done")]

    def wrap(name, function):
        def timed(*args, **kwargs):
            start = time.perf_counter()
            out = function(*args, **kwargs)
            entry = record[name]
            entry["seconds"] += time.perf_counter() - start
            entry["calls"] += 1
            if name != ENVIRONMENT:
                entry["products"].update(call_products(name, args))
                entry["last"] = args  # the last call's arguments (``ppo_update_parts``)
                if name == "ppo_update":  # its minibatch steps (each an actor and its critic)
                    entry["steps"] += int(np.asarray(args[0].counts).sum())
            return out
        return timed

    for owner, attribute, function, name in patched:
        setattr(owner, attribute, wrap(name, function))
    try:
        yield record
    finally:
        for owner, attribute, function, _ in patched:
            setattr(owner, attribute, function)


def _seconds_per_product(run, flops: int, timings: int) -> float:
    """Median seconds of ``run()`` over ``timings`` timings of about 0.05 s each."""
    for _ in range(3):
        run()
    reps = max(3, int(1e8 / flops))
    seconds = []
    for _ in range(timings):
        start = time.perf_counter()
        for _ in range(reps):
            run()
        seconds.append((time.perf_counter() - start) / reps)
    return float(np.median(seconds))


def best_product_rate(m: int, k: int, n: int, timings: int = 5) -> dict:
    """This CPU's best fp32 rate (GFLOP/s) for an (m, k) @ (k, n) product on one thread: the
    fastest of NumPy (OpenBLAS) and torch, each with A stored as is and transposed (the
    kernels' weight gradients multiply a transposed view)."""
    import torch
    from threadpoolctl import threadpool_limits

    rng = np.random.default_rng(0)
    flops = 2 * m * k * n
    a = rng.standard_normal((m, k), dtype=np.float32)
    a_t = np.ascontiguousarray(a.T).T  # the same values, column-major (a transposed view)
    b = rng.standard_normal((k, n), dtype=np.float32)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        with threadpool_limits(limits=1, user_api="blas"):
            ta, tb = torch.from_numpy(a), torch.from_numpy(b)
            tat = torch.from_numpy(np.ascontiguousarray(a.T)).T
            candidates = {
                "numpy": lambda: np.dot(a, b), "numpy_at": lambda: np.dot(a_t, b),
                "torch": lambda: ta @ tb, "torch_at": lambda: tat @ tb}
            rates = {name: flops / _seconds_per_product(run, flops, timings) / 1e9
                     for name, run in candidates.items()}
    finally:
        torch.set_num_threads(threads)
    best = max(rates, key=rates.get)
    return {"m": m, "k": k, "n": n, "gflop_per_s": rates[best], "by": best, "rates": rates}


def kernel_report(record: dict, total_seconds: float, timings: int = 5) -> list[dict]:
    """One row per kernel of a ``timed_kernels`` record: its GFLOP/s, the best GFLOP/s at its
    shapes (their FLOP-weighted harmonic mean: the time its products take at the best rates),
    the ratio, and its share of ``total_seconds``."""
    shapes = sorted({s for entry in record.values() for s in entry["products"]})
    best = {s: best_product_rate(*s, timings=timings) for s in shapes}
    rows = []
    for name, entry in record.items():
        if not entry["products"]:  # the environment: a share, no rate
            rows.append({"name": name, "calls": entry["calls"], "seconds": entry["seconds"],
                         "share": entry["seconds"] / total_seconds, "gflop": 0.0,
                         "gflop_per_s": None, "best_gflop_per_s": None, "ratio": None,
                         "largest_product": None, "shapes": []})
            continue
        flop = sum(2 * m * k * n * c for (m, k, n), c in entry["products"].items())
        at_best = sum(2 * m * k * n * c / (best[(m, k, n)]["gflop_per_s"] * 1e9)
                      for (m, k, n), c in entry["products"].items())
        seconds = entry["seconds"]
        top = max(entry["products"], key=lambda s: 2 * s[0] * s[1] * s[2]
                  * entry["products"][s])
        rows.append({
            "name": name, "calls": entry["calls"], "seconds": seconds,
            "share": seconds / total_seconds, "gflop": flop / 1e9,
            "gflop_per_s": flop / seconds / 1e9, "best_gflop_per_s": flop / at_best / 1e9,
            "ratio": at_best / seconds, "largest_product": list(top),
            "shapes": [{"m": m, "k": k, "n": n, "count": c,
                        "best_gflop_per_s": best[(m, k, n)]["gflop_per_s"],
                        "best_by": best[(m, k, n)]["by"]}
                       for (m, k, n), c in sorted(entry["products"].items())]})
    return sorted(rows, key=lambda r: -r["seconds"])


# PPO's minibatch step, in the parts ``ppo_update_parts`` times alone (each actor and critic)
PPO_PARTS = ("pick", "forward", "backward", "adam")


@learner_kernel
def _time_pick(draws, size, reps):
    """``reps`` minibatch picks of one step (``kernels.smallest``)."""
    total = 0
    for _ in range(reps):
        total += kernels.smallest(draws, size)[0]
    return total


@learner_kernel
def _time_forward(ws, bs, critic, x, activation, reps):
    """``reps`` forward passes of actor 0 and its critic (row ``critic``) on x."""
    total = np.float32(0.0)
    for _ in range(reps):
        total += kernels._forward(ws, bs, 0, x, activation)[-1][0, 0]
        total += kernels._forward(ws, bs, critic, x, activation)[-1][0, 0]
    return total


@learner_kernel
def _time_backward(ws, bs, critic, x, g, activation, reps):
    """``reps`` backward passes of actor 0 and its critic from gradient g (one forward each
    first, untimed by the count: it is outside the loop)."""
    ha = kernels._forward(ws, bs, 0, x, activation)
    hc = kernels._forward(ws, bs, critic, x, activation)
    total = 0.0
    for _ in range(reps):
        total += kernels._backward(ws, 0, ha, g.copy(), activation)[2]
        total += kernels._backward(ws, critic, hc, g.copy(), activation)[2]
    return total


@learner_kernel
def _time_adam(ws, bs, mw, vw, mb, vb, critic, x, g, activation, lr, b1, b2, eps, reps):
    """``reps`` Adam steps of actor 0 and its critic on one step's gradients (computed once)."""
    ha = kernels._forward(ws, bs, 0, x, activation)
    hc = kernels._forward(ws, bs, critic, x, activation)
    gwa, gba, _ = kernels._backward(ws, 0, ha, g.copy(), activation)
    gwc, gbc, _ = kernels._backward(ws, critic, hc, g.copy(), activation)
    for t in range(reps):
        kernels._adam(ws, bs, mw, vw, mb, vb, 0, gwa, gba, 1.0, lr, t + 1.0, b1, b2, eps)
        kernels._adam(ws, bs, mw, vw, mb, vb, critic, gwc, gbc, 1.0, lr, t + 1.0, b1, b2, eps)
    return reps


def ppo_update_parts(args: tuple, step: float, best: dict, reps: int = 2000,
                     timings: int = 5) -> dict:
    """Where a PPO minibatch step's time goes: each part timed alone at the shapes of a
    recorded ``ppo_update`` call (``args``; ``step``: the kernel's seconds per minibatch step
    in the run), actor and critic, median of ``timings``: the pick of the minibatch, the forward
    and backward passes (products, bias, activation) and Adam; "rest" is the step less these
    (the gather of the pairs, the advantages' normalisation, the loss's per-pair loop of
    softmax, ratio and gradients). ``best``: the CPU's best rate per product shape, so the
    step's products at those rates are set beside the passes that hold them. The parts run on
    the benchmark's own networks after its training (Adam moves them)."""
    adam, data, params, _ = args
    ws, bs, mw, vw, mb, vb, steps, lrs, counts, b1, b2, eps = adam
    size, activation, critic = int(params.size), int(params.activation), int(counts.size)
    x = np.ascontiguousarray(data.obs[0, :size])
    g = np.random.default_rng(0).standard_normal((size, ws[-1].shape[2])).astype(np.float32)
    draws = np.ascontiguousarray(data.draws[0, 0])
    calls = {"pick": lambda n: _time_pick(draws, size, n),
             "forward": lambda n: _time_forward(ws, bs, critic, x, activation, n),
             "backward": lambda n: _time_backward(ws, bs, critic, x, g, activation, n),
             "adam": lambda n: _time_adam(ws, bs, mw, vw, mb, vb, critic, x, g, activation,
                                          float(lrs[0]), b1, b2, eps, n)}
    parts = {}
    for name, call in calls.items():
        call(2)  # compile (or load) first
        runs = []
        for _ in range(timings):
            start = time.perf_counter()
            call(reps)
            runs.append((time.perf_counter() - start) / reps)
        parts[name] = float(np.median(runs))
    products = sum(2 * m * k * n / (best[(m, k, n)]["gflop_per_s"] * 1e9)
                   for m, k, n in mlp_products(ws, size, backward=True)) * 2  # actor, critic
    rest = step - sum(parts.values())
    return {"step_us": 1e6 * step, "products_at_best_us": 1e6 * products,
            "parts": [{"name": n, "us": 1e6 * t, "share": t / step} for n, t in
                      [*parts.items(), ("rest", rest)]]}


def ppo_parts_line(parts: dict) -> str:
    """``ppo_update_parts`` in one line: the step, its products at the best rates, each part's
    share."""
    shares = ", ".join(f"{p['name']} {p['share']:.0%}" for p in parts["parts"])
    return (f"ppo_update per minibatch step (actor and critic): {parts['step_us']:.0f} us, its "
            f"products at the best rates {parts['products_at_best_us']:.0f} us; {shares} (rest: "
            "the gather, the advantages' normalisation, the loss's per-pair loop)")


def bench_kernels(config: Config, method: str = "magail_optimal", seeds: int = 10,
                  episodes: int = 100, timings: int = 5) -> dict:
    """Train ``seeds`` runs of ``method`` as one group for ``episodes`` episodes each (after an
    untimed warm-up that compiles the kernels), with the kernels timed; then time the best
    products. Returns the CPU, the BLAS kernels, the run's seconds and the per-kernel rows."""
    from threadpoolctl import threadpool_info

    from auvpaper.bench import bench_train
    from auvpaper.pipeline.provenance import cpu_kind

    bench_train(config, 1, method, episodes=2)  # compile (or load) every kernel, untimed
    with timed_kernels() as record:
        start = time.perf_counter()
        run = bench_train(config, seeds, method, episodes=episodes, warm=False)
        seconds = time.perf_counter() - start
    rows = kernel_report(record, seconds, timings=timings)
    ppo = record.get("ppo_update")
    parts = None
    if ppo is not None and ppo["last"] is not None:
        best = {(s["m"], s["k"], s["n"]): {"gflop_per_s": s["best_gflop_per_s"]}
                for r in rows if r["name"] == "ppo_update" for s in r["shapes"]}
        parts = ppo_update_parts(ppo["last"], ppo["seconds"] / ppo["steps"], best,
                                 timings=timings)
    blas = [{"internal_api": i.get("internal_api"), "architecture": i.get("architecture"),
             "version": i.get("version")} for i in threadpool_info()
            if i.get("user_api") == "blas"]
    return {"cpu": cpu_kind(), "blas": blas, "method": method, "seeds": seeds,
            "episodes_per_run": episodes, "seconds": seconds,
            "env_steps_per_run": run["env_steps_per_run"], "kernels": rows,
            "kernels_share": sum(r["share"] for r in rows if r["ratio"] is not None),
            "environment_share": sum(r["share"] for r in rows if r["ratio"] is None),
            "ppo_update_parts": parts}

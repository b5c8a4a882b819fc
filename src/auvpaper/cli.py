"""The ``auvpaper`` command line."""

from __future__ import annotations

import argparse
import json
import os
import sys

from auvpaper.config import (
    EXPERT_KIND,
    IMITATION_KINDS,
    PPO_KINDS,
    ConfigError,
    load_config,
    with_followers,
    with_model,
    with_three_d,
)
from auvpaper.rl.precision import MATMUL_CHOICES


def _cmd_calibrate(args: argparse.Namespace) -> int:
    from auvpaper.sim.calibration import calibrate

    cal = calibrate(load_config(args.config))
    if args.json:
        print(json.dumps(cal.to_json()))
        return 0
    print("steady straight speed")
    for s in cal.straight:
        print(f"  rotor {s.rotor:7.1f} rad/s: {s.speed:.3f} m/s "
              f"(90 % after {s.time_to_90pct_s:.1f} s)")
    print("steady turns")
    for t in cal.turns:
        print(
            f"  Fin1 {t.fin1:+.3f} rad, rotor {t.rotor:7.1f}: radius {t.radius_m:5.2f} m, "
            f"speed {t.speed:.3f} m/s (-{t.speed_drop_pct:.1f} %), turns {t.direction}"
        )
    return 0


def _bench_model(cfg, model: str):
    """``cfg`` with the vehicle model of ``bench env --models``; ``three_d``: the 6-DOF model in
    the 3-D task (SPEC §14)."""
    if model == "three_d":
        return with_three_d(with_model(cfg, "six_dof", "--models"), True)
    return with_model(cfg, model, "--models")


def _at_least_one(text: str) -> int:
    """An argparse type: a whole number of at least 1 (argparse names the option it came from)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _stamped(results: list[dict]) -> list[dict]:
    """Benchmark results with the commit and the CPU they were measured at (``git_commit``, as
    every HDF5 file records it; ``cpu``), so a page built from them names its run."""
    from auvpaper.data.demos import git_commit
    from auvpaper.pipeline.provenance import cpu_kind

    commit, cpu = git_commit(), cpu_kind()
    return [r | {"git_commit": commit, "cpu": cpu} for r in results]


DIGEST_TASKS = {"planar": "dense_closure", "six_dof": "dense_closure", "three_d": "ridge"}


def _cmd_digest(args: argparse.Namespace) -> int:
    from auvpaper.config import from_dict
    from auvpaper.config_schema import deep_merge
    from auvpaper.env.digest import episode_digest

    cfg = load_config(args.config)
    changes = {"world": {"delay_s": args.delay, "packet_loss": args.loss},
               **({"three_d": {"delay_depth": True}} if args.delay_depth else {})}
    results = []
    for model in args.models:
        base = _bench_model(cfg, model)
        config = from_dict(deep_merge(base.merged, changes), "auvpaper digest options",
                           study=False)
        task = args.task or DIGEST_TASKS[model]
        results.append({"model": model, "task": task, "digest": episode_digest(
            config, task, args.envs, args.steps), "delay_s": args.delay,
            "packet_loss": args.loss, "delay_depth": args.delay_depth, "num_envs": args.envs,
            "steps": args.steps})
    results = _stamped(results)
    if args.json:
        print(json.dumps(results))
        return 0
    for r in results:
        print(f"{r['model']:>8} {r['task']:<14} {r['digest']}")
    return 0


def _cmd_bench_env(args: argparse.Namespace) -> int:
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from auvpaper.bench import bench_env_cases

    cfg = load_config(args.config)
    sizes = [args.num_envs] if args.num_envs else list(cfg.bench.num_envs)
    steps = args.steps or cfg.bench.steps
    repeats = args.repeats or cfg.bench.repeats
    configs = [_bench_model(with_followers(cfg, n, "--followers"), m)
               for m in (args.models or [cfg.vehicle.model])
               for n in (args.followers or [cfg.formation.followers])]
    if args.torchrl:
        if len(configs) > 1:
            print("auvpaper bench env --torchrl times one column length: pass one --followers",
                  file=sys.stderr)
            return 2
        return _bench_torchrl(configs[0], sizes, steps, args)
    results = _stamped(bench_env_cases([(c, n) for c in configs for n in sizes], steps,
                                       task=args.task, repeats=repeats))
    first = {(r["followers"], r["num_envs"]): r["agent_steps_per_s"] for r in results[::-1]}
    for r in results:  # the speed relative to the first model timed at the same size
        r["ratio_to_first_model"] = r["agent_steps_per_s"] / first[r["followers"], r["num_envs"]]
    if args.json:
        print(json.dumps(results[0] if len(results) == 1 else results))
        return 0
    print(f"task {args.task}, {steps} steps, one thread, random actions, finished rows reset; "
          "an agent-step is one vehicle's control period; the median of "
          f"{repeats} interleaved passes")
    print(f"{'model':>8} {'followers':>9} {'num_envs':>9} {'steps/s':>11} {'agent-steps/s':>14} "
          f"{'us/agent-step':>14} {'ms/step':>9} {'episodes':>9} {'ratio':>6}")
    for r in results:
        print(f"{r['model']:>8} {r['followers']:>9} {r['num_envs']:>9} "
              f"{r['env_steps_per_s']:>11,.0f} {r['agent_steps_per_s']:>14,.0f} "
              f"{r['us_per_agent_step']:>14.3f} {1e3 * r['seconds'] / r['steps']:>9.3f} "
              f"{r['episodes_finished']:>9} {r['ratio_to_first_model']:>6.2f}")
    return 0


def _bench_torchrl(cfg, sizes: list[int], steps: int, args: argparse.Namespace) -> int:
    """``bench env --torchrl``: env-steps/s of the raw batch, the batched TorchRL environment and
    (one env) TorchRL's PettingZooWrapper over the PettingZoo view, full and minimal infos."""
    from auvpaper.bench import bench_env, bench_pettingzoo_wrapper, bench_torchrl

    try:
        import torchrl  # noqa: F401
    except ImportError as exc:
        print(f"auvpaper bench env --torchrl needs the optional torchrl ({exc}); "
              "pip install -e '.[benchmarl]'", file=sys.stderr)
        return 2
    rows = []
    for n in sizes:
        raw = bench_env(cfg, n, steps, task=args.task)
        rows.append({"num_envs": n, "raw_env_steps_per_s": raw["env_steps_per_s"],
                     "torchrl_env_steps_per_s":
                         bench_torchrl(cfg, n, steps, task=args.task)["env_steps_per_s"]})
    wrapper = {m: bench_pettingzoo_wrapper(cfg, steps, task=args.task, minimal_infos=m)
               ["env_steps_per_s"] for m in (False, True)}
    if args.json:
        print(json.dumps({"task": args.task, "followers": cfg.formation.followers,
                          "steps": steps, "threads": 1, "sizes": rows,
                          "pettingzoo_wrapper_env_steps_per_s": wrapper[False],
                          "pettingzoo_wrapper_minimal_infos_env_steps_per_s": wrapper[True]}))
        return 0
    print(f"env-steps/s (task {args.task}, {cfg.formation.followers} follower(s), {steps} steps, "
          "one thread, random actions, finished envs reset as collectors do)")
    print(f"{'num_envs':>9} {'raw batch':>11} {'TorchRL env':>12} {'TorchRL/raw':>12}")
    for r in rows:
        raw, trl = r["raw_env_steps_per_s"], r["torchrl_env_steps_per_s"]
        print(f"{r['num_envs']:>9} {raw:>11,.0f} {trl:>12,.0f} {trl / raw:>11.0%}")
    print(f"PettingZooWrapper over parallel_env (one env): {wrapper[False]:,.0f} "
          f"(minimal_infos=True: {wrapper[True]:,.0f})")
    return 0


def _cmd_bench_benchmarl(args: argparse.Namespace) -> int:
    """``bench benchmarl``: our trainer's IPPO for ``--episodes``, then BenchMARL's default IPPO
    for as many env steps (rounded up to its 6000-step batches) on each ``--paths``; env-steps/s
    and the mean return of the last 6000 env steps, per agent. One thread, one seed."""
    try:
        import benchmarl  # noqa: F401
    except ImportError as exc:
        print(f"auvpaper bench benchmarl needs the optional benchmarl ({exc}); "
              "pip install -e '.[benchmarl]'", file=sys.stderr)
        return 2
    from auvpaper.bench import LATE_WINDOW, bench_benchmarl, bench_train

    algorithm = args.algorithm
    cfg = load_config(args.config)
    if algorithm not in cfg.methods:  # mappo: the one of methods/more_methods.yaml
        cfg = load_config(args.config, overrides={"methods": {
            algorithm: {"kind": algorithm, "ppo": "paper"}}})
    ours = bench_train(cfg, seeds=1, method=algorithm, episodes=args.episodes)
    frames = args.frames or int(-(-ours["env_steps_per_run"] // LATE_WINDOW) * LATE_WINDOW)
    rows = [{"path": f"auvpaper trainer ({algorithm})", "frames": ours["env_steps_per_run"],
             "env_steps_per_s": ours["env_steps_per_s"], "collection_env_steps_per_s": None,
             "late_return_leader": ours["late_return_leader"],
             "late_return_follower": ours["late_return_follower"]}]
    rows += [bench_benchmarl(args.config, frames, path=p, algorithm=algorithm)
             for p in args.paths]
    if args.json:
        print(json.dumps(rows))
        return 0
    print(f"{algorithm.upper()}, one seed, one thread; return = mean episode return of the last "
          f"{LATE_WINDOW} env steps")
    print(f"{'path':<26} {'env steps':>10} {'steps/s':>9} {'collect/s':>10} "
          f"{'return leader':>14} {'return follower':>16}")
    for r in rows:
        name = r["path"] if r["path"].startswith("auvpaper") else f"BenchMARL, {r['path']}"
        collect = r["collection_env_steps_per_s"]
        print(f"{name:<26} {r['frames']:>10,.0f} {r['env_steps_per_s']:>9,.0f} "
              f"{'' if collect is None else f'{collect:,.0f}':>10} "
              f"{r['late_return_leader']:>14.1f} {r['late_return_follower']:>16.1f}")
    return 0


def _cmd_bench_train(args: argparse.Namespace) -> int:
    from auvpaper.bench import bench_train

    configs = ([load_config(args.config)] if not args.matmul else
               [load_config(args.config, overrides={"training": {"matmul": mm}})
                for mm in args.matmul])  # one config per precision timed
    results = _stamped([bench_train(cfg, seeds=k, method=args.method, episodes=args.episodes,
                                    threads=args.threads, repeat=args.repeat)
                        for k in args.seeds for cfg in configs])
    if args.json:
        print(json.dumps(results[0] if len(results) == 1 else results))
        return 0
    base = results[0]["episodes_per_s"]
    print(f"{args.method}, {args.episodes} episodes per run, {args.threads} thread(s); "
          "aggregate over the runs of one group:")
    print(f"{'seeds':>6} {'matmul':>7} {'episodes/s':>11} {'per run':>8} {'vs first':>9} "
          f"{'PPO update GFLOP/s':>19} {'update share':>13} {'discriminator share':>20}")
    for r in results:
        per_run = r["episodes_per_s"] / r["seeds"]
        print(f"{r['seeds']:>6} {r['matmul'] or '-':>7} {r['episodes_per_s']:>11.1f} "
              f"{per_run:>8.1f} "
              f"{r['episodes_per_s'] / base:>8.2f}x {r['ppo_update_gflop_per_s']:>19.1f} "
              f"{r['ppo_update_share']:>12.0%} {r['discriminator_share']:>19.0%}")
    return 0


def _cmd_bench_products(args: argparse.Namespace) -> int:
    """``bench products``: fp32 and bf16 products in torch, one thread, and the CPU's bf16
    features (what mixed precision could buy here)."""
    from auvpaper.bench import bench_products
    from auvpaper.rl.precision import BF16_FEATURES, bf16_features

    found = bf16_features()
    rows = bench_products(timings=args.timings)
    if args.json:
        print(json.dumps({"bf16_features": found, "products": rows}))
        return 0
    print(f"bf16 product hardware ({' or '.join(BF16_FEATURES)} in /proc/cpuinfo): "
          f"{', '.join(found) or 'none: torch emulates bf16 products'}")
    print(f"{'product':>16} {'fp32 GFLOP/s':>13} {'bf16 GFLOP/s':>13} {'bf16 / fp32':>12}")
    for r in rows:
        print(f"{r['m']:>6} x{r['k']:>4} x{r['n']:>4} {r['fp32_gflop_per_s']:>13.1f} "
              f"{r['bf16_gflop_per_s']:>13.1f} {r['bf16_over_fp32']:>11.2f}x")
    return 0


def _cmd_bench_kernels(args: argparse.Namespace) -> int:
    """``bench kernels``: each training kernel's rate against the CPU's best at its shapes."""
    from auvpaper.bench_kernels import bench_kernels, ppo_parts_line
    from auvpaper.config import kind_of

    cfg = load_config(args.config)
    imitating = [m for m, spec in cfg.methods.items()
                 if kind_of(spec.kind).ppo and kind_of(spec.kind).imitation]
    if args.method not in imitating:
        raise SystemExit(f"auvpaper bench kernels: --method {args.method!r} is not a magail "
                         f"method of the config (methods: {', '.join(imitating)})")
    out = _stamped([bench_kernels(cfg, method=args.method, seeds=args.seeds,
                                  episodes=args.episodes, timings=args.timings)])[0]
    if args.json:
        print(json.dumps(out["kernels"] if not args.full else out))
        return 0
    blas = ", ".join(f"{b['internal_api']} {b['version']} ({b['architecture']})"
                     for b in out["blas"])
    print(f"{out['cpu']}; BLAS: {blas or 'none found'}")
    print(f"{out['method']}: {out['seeds']} runs x {out['episodes_per_run']} episodes in one "
          f"group, {out['seconds']:.1f} s: kernels {out['kernels_share']:.0%}, environment "
          f"{out['environment_share']:.0%}, the rest (GAE, sampling, Python) "
          f"{1 - out['kernels_share'] - out['environment_share']:.0%}")
    print(f"{'kernel':<22} {'calls':>7} {'share':>6} {'GFLOP/s':>8} {'best at shapes':>15} "
          f"{'ratio':>6}  largest product")
    for r in out["kernels"]:
        if r["ratio"] is None:
            continue
        m, k, n = r["largest_product"]
        print(f"{r['name']:<22} {r['calls']:>7} {r['share']:>6.0%} {r['gflop_per_s']:>8.1f} "
              f"{r['best_gflop_per_s']:>15.1f} {r['ratio']:>6.2f}  {m} x {k} x {n}")
    if out["ppo_update_parts"]:
        print(ppo_parts_line(out["ppo_update_parts"]))
    return 0


def _cmd_demos_inspect(args: argparse.Namespace) -> int:
    from auvpaper.data.demos import inspect

    info = inspect(args.file)
    if args.json:
        print(json.dumps(info))
        return 0
    print(f"{info['file']}: {info['episodes']} episodes, {info['steps']} steps, "
          f"success rate {info['success_rate']:.2f}")
    width = max(8, *(len(agent) for agent in info["agents"]))
    for agent, a in info["agents"].items():
        print(f"  {agent:{width}s} return {a['mean_return']:7.1f} +- {a['std_return']:5.1f}, "
              f"obstacle detected in {100 * a['obstacle_share']:.1f} % of pairs")
        c = info["channels"][agent]
        if "depth_m" in c:  # the 6-DOF model's depth, the 3-D task's e_z
            extra = (f", mean |e_z| {c['mean_abs_e_z']:.2f} m" if "mean_abs_e_z" in c else "")
            print(f"  {'':{width}s} depth {c['depth_m'][0]:.1f}-{c['depth_m'][1]:.1f} m{extra}; "
                  f"observation {' '.join(c['fields'])}")
    for key, value in info["attrs"].items():
        print(f"  {key}: {value}")
    return 0


def _cmd_coverage(args: argparse.Namespace) -> int:
    from auvpaper.eval.coverage import config_design, format_result, simulate

    options = {k: getattr(args, k) for k in ("experts", "seeds_per_expert", "between", "within",
                                             "kind", "statistic", "rate", "episodes", "shift",
                                             "studies", "seed")}
    design = config_design(load_config(args.config), paired=args.paired, **options)
    result = simulate(design)
    print(json.dumps(result) if args.json else format_result(result))
    return 0


def _cmd_schedule(args: argparse.Namespace) -> int:
    """``schedule``: the default run's makespan at each core count, simulated."""
    from pathlib import Path

    from auvpaper.pipeline.schedule import (
        dry_run,
        load_stacking,
        parse_jobs,
        run_log,
        schedules,
    )

    cfg = load_config(args.config)
    log = Path(args.log) if args.log else run_log(args.run)
    measured = parse_jobs(log.read_text(errors="replace"))
    if not any(j.seconds is not None for j in measured):
        raise SystemExit(f"auvpaper schedule: {log} holds no finished job")
    kinds = {name: m.kind for name, m in cfg.methods.items()} | {"expert": EXPERT_KIND}
    configs = [args.config] if args.config else []
    rows = schedules(measured, {c: dry_run(c, args.workdir, configs) for c in args.cores},
                     load_stacking(args.stacking or []), kinds)
    if args.json:
        print(json.dumps({"log": str(log), "rows": rows}))
        return 0
    if args.markdown:
        from auvpaper.pipeline.provenance import cpu_kind
        from auvpaper.pipeline.schedule import schedule_markdown

        print(schedule_markdown(rows, log, args.cpu or cpu_kind()))
        return 0
    print(f"job times from {log}; stacking from {', '.join(args.stacking or []) or 'none'}")
    print(f"speed-up over {rows[0]['speedup_over']} cores")
    print(f"{'cores':>5} {'jobs':>5} {'makespan':>9} {'speed-up':>9} {'busy core-s':>12} "
          f"{'critical path':>14}  through")
    for r in rows:
        print(f"{r['cores']:>5} {r['jobs']:>5} {r['makespan_s'] / 60:>7.1f} m "
              f"{r['speedup']:>8.2f}x {r['busy_core_s']:>12,.0f} "
              f"{r['critical_path_s'] / 60:>12.1f} m  {' > '.join(r['critical_path'])}")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from auvpaper.eval.reference import (
        PACKAGED,
        compare,
        format_comparison,
        load_reference,
        run_reference,
    )

    run = run_reference(args.run)
    reference = load_reference(args.reference or PACKAGED)
    table = compare(run, reference, load_config(args.config).claims.bootstrap)
    if args.json:
        print(table.to_json(orient="records"))
    else:
        print(format_comparison(table, run, reference), end="")
    return 0


def _config_and_json(parser: argparse.ArgumentParser, json_help: str = "print one JSON object"):
    """The options every config-reading command has: ``--config`` and ``--json``."""
    parser.add_argument("--config", help="YAML file merged over the default config.yaml")
    parser.add_argument("--json", action="store_true", help=json_help)


def _cmd_resume(args: argparse.Namespace) -> int:
    from pathlib import Path

    from auvpaper.pipeline.resume import StillRunning, resume

    extra = args.snakemake_args[1:] if args.snakemake_args[:1] == ["--"] else args.snakemake_args
    try:
        return resume(Path(args.directory), extra, cores=args.cores)
    except StillRunning as exc:
        print(f"auvpaper resume: {exc}", file=sys.stderr)
        return 3


def build_parser() -> argparse.ArgumentParser:
    """Every subcommand and its options, one argparse declaration each (long because each
    option is one call; split by command, the calls would only move)."""
    parser = argparse.ArgumentParser(prog="auvpaper", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    cal = sub.add_parser("calibrate", help="steady speeds and turning circles of the vehicle")
    _config_and_json(cal)
    cal.set_defaults(func=_cmd_calibrate)

    dig = sub.add_parser("digest", help="a digest of the environment's episodes (random actions "
                         "under a delay and packet loss): compare two checkouts on one machine")
    dig.add_argument("--models", nargs="+", choices=list(DIGEST_TASKS), default=list(DIGEST_TASKS),
                     help="vehicle models (three_d: six_dof in the 3-D task); default: all three")
    dig.add_argument("--task", help="the task of every model (default: dense_closure, and ridge "
                     "for three_d)")
    dig.add_argument("--delay", type=float, default=0.6, help="world.delay_s (s)")
    dig.add_argument("--loss", type=float, default=0.2, help="world.packet_loss")
    dig.add_argument("--delay-depth", action="store_true", help="three_d.delay_depth: true")
    dig.add_argument("--envs", type=_at_least_one, default=8, help="parallel episodes")
    dig.add_argument("--steps", type=_at_least_one, default=60, help="control steps")
    _config_and_json(dig, "print a JSON list, one object per model")
    dig.set_defaults(func=_cmd_digest)

    bench = sub.add_parser("bench", help="throughput benchmarks")
    bench_sub = bench.add_subparsers(dest="target", required=True)
    env = bench_sub.add_parser("env", help="agent-steps per second of the batched environment")
    env.add_argument("--num-envs", type=int, help="parallel episodes (default: bench.num_envs)")
    env.add_argument("--steps", type=int, help="control steps to time (default: bench.steps)")
    env.add_argument("--repeats", type=_at_least_one,
                     help="interleaved passes of every case, the median kept (default: "
                     "bench.repeats)")
    env.add_argument("--task", default="original")
    env.add_argument("--followers", type=int, nargs="+", help="column lengths n to time, e.g. "
                     "1 2 3 4 (default: formation.followers)")
    env.add_argument("--models", nargs="+", choices=["planar", "six_dof", "three_d"],
                     help="vehicle models (three_d: six_dof in the 3-D task) to time "
                     "(vehicle.model; default: the config's); the ratio column is each "
                     "one's speed over the first's")
    env.add_argument("--torchrl", action="store_true", help="also time the batched TorchRL env "
                     "and TorchRL's PettingZooWrapper path (needs the benchmarl extra)")
    _config_and_json(env, "print JSON")
    env.set_defaults(func=_cmd_bench_env)
    trn = bench_sub.add_parser("train", help="training throughput of a group of seeds "
                               "(aggregate episodes/s)")
    trn.add_argument("--seeds", type=int, nargs="+", default=[1],
                     help="group sizes K to time, e.g. 1 3 10 30 (the first is the reference)")
    trn.add_argument("--method", default="ippo", help="an ippo or magail method (config key "
                     "methods)")
    trn.add_argument("--episodes", type=int, default=300, help="training episodes per run")
    trn.add_argument("--threads", type=int, default=1, help="torch threads")
    trn.add_argument("--repeat", type=_at_least_one, default=1, help="time each group this "
                     "many times and report the fastest (a shared machine's other load slows the "
                     "rest)")
    trn.add_argument("--matmul", nargs="+", choices=MATMUL_CHOICES,
                     help="the discriminators' product precisions to time, each K in turn "
                     "(training.matmul; default: the config's); bf16 falls back to fp32 on a "
                     "CPU without bf16 hardware, and the matmul column says which ran")
    _config_and_json(trn)
    trn.set_defaults(func=_cmd_bench_train)

    bml = bench_sub.add_parser("benchmarl", help="BenchMARL's default IPPO on the batched env and "
                               "through PettingZooWrapper beside our trainer (benchmarl extra)")
    bml.add_argument("--episodes", type=int, default=1000,
                     help="our trainer's budget; BenchMARL gets as many env steps")
    bml.add_argument("--frames", type=int, help="BenchMARL's env steps instead")
    bml.add_argument("--paths", nargs="+", default=["batched", "pettingzoo"],
                     choices=["batched", "pettingzoo"])
    bml.add_argument("--algorithm", default=EXPERT_KIND,
                     choices=[k for k in PPO_KINDS if k not in IMITATION_KINDS],
                     help="ours and BenchMARL's IPPO, or both MAPPOs (centralised critics)")
    _config_and_json(bml, "print JSON")
    bml.set_defaults(func=_cmd_bench_benchmarl)

    prd = bench_sub.add_parser("products", help="fp32 and bf16 matrix products in torch, one "
                               "thread, and the CPU's bf16 features")
    prd.add_argument("--timings", type=int, default=5, help="timings per product (median)")
    prd.add_argument("--json", action="store_true", help="print one JSON object")
    prd.set_defaults(func=_cmd_bench_products)

    krn = bench_sub.add_parser(
        "kernels", help="each training kernel's fp32 product rate against this CPU's best at "
        "the same shapes, and its share of a MAGAIL training group")
    krn.add_argument("--method", default="magail_optimal", help="a magail method (config key "
                     "methods): every kernel runs in its training")
    krn.add_argument("--seeds", type=int, default=10, help="runs in the group (the default "
                     "run's batch: 10)")
    krn.add_argument("--episodes", type=int, default=100, help="training episodes per run")
    krn.add_argument("--timings", type=int, default=5, help="timings per product (median)")
    krn.add_argument("--full", action="store_true", help="with --json: also the CPU, BLAS and "
                     "run time (one object instead of the list of kernels)")
    _config_and_json(krn)
    krn.set_defaults(func=_cmd_bench_kernels)

    cov = sub.add_parser(
        "coverage", help="coverage and width of the study's intervals on simulated studies",
        description="Simulated studies at a design (default: the config's experts.seeds and "
        "runs.seeds): K experts with n seeds each, run value = expert effect N(0, between) + "
        "seed effect N(0, within) (success: the same on the logit scale around --rate, "
        "--episodes binomial episodes per run). Prints how often the study's own interval "
        "(auvpaper.eval.stats) covers the true value, and its mean width.")
    cov.add_argument("--experts", type=int, help="expert replicates K (default: the config's)")
    cov.add_argument("--seeds-per-expert", type=int, help="imitation seeds per expert n")
    cov.add_argument("--between", type=float, default=1.0, help="sd of the expert effect")
    cov.add_argument("--within", type=float, default=1.0, help="sd of the seed effect")
    cov.add_argument("--kind", choices=["mean", "success", "improvement"], default="mean",
                     help="a continuous score, success rates over episodes, or the probability "
                     "of improvement of one method over another")
    cov.add_argument("--statistic", choices=["mean", "iqm"], default="mean")
    cov.add_argument("--rate", type=float, default=0.97, help="success rate (--kind success)")
    cov.add_argument("--episodes", type=int, help="episodes per run (default: "
                     "evaluation.episodes)")
    cov.add_argument("--paired", action="store_true", help="the difference of two methods "
                     "that share each run's expert and seed (paired and unpaired intervals; "
                     "with --kind improvement: the paired probability of improvement)")
    cov.add_argument("--shift", type=float, default=0.0, help="--kind improvement: the first "
                     "method's runs minus the second's (in the spreads' unit)")
    cov.add_argument("--studies", type=int, default=800, help="simulated studies")
    cov.add_argument("--seed", type=int, default=0, help="the simulation's random seed")
    _config_and_json(cov)
    cov.set_defaults(func=_cmd_coverage)

    sch = sub.add_parser(
        "schedule", help="the default run's time at each number of cores, simulated from a "
        "measured run's job times",
        description="Snakemake's dry run at each --cores (in --workdir) gives the jobs and how "
        "the training splits; the measured run's log gives each job's time (a seed group of "
        "another size: rescaled by the stacking factors of --stacking); a greedy simulation "
        "of the scheduler gives the makespan.")
    sch.add_argument("run", help="the measured run's folder (its .snakemake/log)")
    sch.add_argument("--log", help="a Snakemake log instead of the run's last complete one")
    sch.add_argument("--cores", type=int, nargs="+", default=[1, 2, 4, 8, 16])
    sch.add_argument("--stacking", nargs="+", help="`auvpaper bench train --seeds 1 2 5 10 "
                     "--json` outputs (one per method kind)")
    sch.add_argument("--workdir", default=".", help="the checkout whose dry runs to simulate")
    sch.add_argument("--markdown", action="store_true", help="print the docs' table")
    sch.add_argument("--cpu", help="the CPU the run was measured on (default: this one's)")
    _config_and_json(sch)
    sch.set_defaults(func=_cmd_schedule)

    cmp = sub.add_parser(
        "compare", help="a run's Table 3 and claims against a reference run's",
        description="Cell by cell and claim by claim: does RUN (a folder whose results/ the "
        "default pipeline wrote) agree with REFERENCE (a results/reference.json; default: the "
        "published run shipped with auvpaper) within the intervals? Tells a draw (another CPU "
        "kind, other seeds) from a broken install.")
    cmp.add_argument("run", help="the run's folder (holding results/)")
    cmp.add_argument("reference", nargs="?", help="a reference.json (default: the published)")
    cmp.add_argument("--config", help="YAML file merged over config.yaml (claims.bootstrap)")
    cmp.add_argument("--json", action="store_true", help="print the rows as JSON")
    cmp.set_defaults(func=_cmd_compare)

    demos = sub.add_parser("demos", help="demonstration files")
    demos_sub = demos.add_subparsers(dest="action", required=True)
    ins = demos_sub.add_parser("inspect", help="summary of a demonstration file")
    ins.add_argument("file")
    ins.add_argument("--json", action="store_true", help="print one JSON object")
    ins.set_defaults(func=_cmd_demos_inspect)

    res = sub.add_parser(
        "resume", help="rerun the pipeline after a crash (unlock, rerun incomplete jobs)",
        description="After a hard kill: check that no Snakemake process or Slurm job of the old "
        "run is still at work here, remove the stale lock and temporary files, rerun with "
        "--rerun-incomplete. Arguments after -- go to snakemake (e.g. --configfile F).")
    res.add_argument("--cores", default="2", help="snakemake --cores (default 2)")
    res.add_argument("--directory", default=".", help="the pipeline's folder (default: here)")
    res.add_argument("snakemake_args", nargs=argparse.REMAINDER,
                     help="-- then arguments for snakemake")
    res.set_defaults(func=_cmd_resume)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ConfigError, ValueError, OSError) as exc:
        print(f"auvpaper: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

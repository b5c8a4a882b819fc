"""The index of the default run's outputs (docs/outputs.md): each output path pattern, the rule
that writes it and what it holds, from the workflow itself: the rules' docstrings
(``snakemake --list-rules``) and the jobs of a forced dry run of the default target, so the
index cannot drift from the rules."""

from __future__ import annotations

import re
import subprocess
from collections.abc import Iterable
from pathlib import Path

from auvpaper.pipeline.schedule import Job, dependencies, parse_jobs

# numbered parts of output paths and rule names -> their placeholder
_PATTERNS = ((re.compile(r"/seed\d+/"), "/seed{s}/"), (re.compile(r"/e\d+/"), "/e{k}/"),
             (re.compile(r"/e\d+_"), "/e{k}_"))
_GROUP = re.compile(r"_seeds\d+(?:-\d+)?$")


def rule_docs(listing: str) -> dict[str, str]:
    """rule -> its docstring, from ``snakemake --list-rules`` (``name (doc, wrapped)``)."""
    docs: dict[str, str] = {}
    current = None
    for line in listing.splitlines():
        if not line.strip() or line.startswith(("Using ", "Building ", "Assuming ")):
            continue
        if not line.startswith(" "):
            name, _, doc = line.partition(" (")
            current = name.strip()
            docs[current] = doc
        elif current is not None:
            docs[current] += " " + line.strip()
    return {name: re.sub(r"\s+", " ", doc).removesuffix(")").strip()
            for name, doc in docs.items()}


def family(rule: str) -> str:
    """A rule's name without its seed group: ``train_ippo_seeds1-10`` -> ``train_ippo``."""
    return _GROUP.sub("", rule)


def pattern(path: str) -> str:
    """An output path with its seed and replicate numbers as placeholders."""
    for regex, placeholder in _PATTERNS:
        path = regex.sub(placeholder, path)
    return path


def _merge(paths: Iterable[str]) -> list[str]:
    """Paths in brace form: the same stem in several formats (``fig08.{pdf,png}``), then the
    same folder and format(s) for several stems (``seed{s}/{continuous,original}.h5``)."""
    by_stem: dict[str, list[str]] = {}
    for path in paths:
        stem, dot, ext = path.rpartition(".")
        by_stem.setdefault(stem if dot else path, []).append(ext if dot else "")
    formats = {stem: "" if exts == [""] else "." + (exts[0] if len(exts) == 1 else
                                                    "{" + ",".join(sorted(exts)) + "}")
               for stem, exts in by_stem.items()}
    by_folder: dict[tuple[str, str], list[str]] = {}
    for stem, ext in formats.items():
        folder, _, name = stem.rpartition("/")
        by_folder.setdefault((folder, ext), []).append(name)
    out = []
    for (folder, ext), names in by_folder.items():
        name = names[0] if len(names) == 1 else "{" + ",".join(sorted(names)) + "}"
        out.append(f"{folder}/{name}{ext}" if folder else f"{name}{ext}")
    return sorted(out)


def index(jobs: Iterable[Job], docs: dict[str, str],
          methods: Iterable[str] = ()) -> list[tuple[str, list[str], str]]:
    """(rule, its output path patterns, what it holds) per rule of ``jobs``, in the pipeline's
    order (how many jobs come before its first, then its name): a rule's seed groups are one
    rule, and the rules of every method of ``methods`` one ``train_{method}``
    (``evaluate_{method}``); the description is the rule's docstring."""
    methods = sorted(methods, key=len, reverse=True)  # magail_optimal before a prefix of it

    def general(text: str, sep: str) -> str:
        for m in methods:
            text = text.replace(f"{sep}{m}{sep if sep == '/' else ''}",
                                f"{sep}{{method}}{sep if sep == '/' else ''}")
        return text

    described = {family(rule): doc for rule, doc in docs.items() if doc}
    jobs = list(jobs)
    deps = dependencies(jobs)
    depth: dict[int, int] = {}

    def level(jid: int) -> int:  # the longest chain of jobs before it: the pipeline's order
        if jid not in depth:
            depth[jid] = 1 + max((level(d) for d in deps[jid]), default=-1)
        return depth[jid]

    rows: dict[str, tuple[set[str], str]] = {}
    first: dict[str, tuple[int, str]] = {}
    for job in jobs:
        rule = family(job.rule)
        paths, _ = rows.setdefault(general(rule, "_"), (set(), described.get(rule, "")))
        paths.update(general(pattern(out), "/") for out in job.outputs)
        name = general(rule, "_")
        first[name] = min(first.get(name, (level(job.jobid), name)), (level(job.jobid), name))
    return [(name, _merge(paths), doc) for name, (paths, doc) in
            sorted(rows.items(), key=lambda item: first[item[0]]) if paths]


def snakemake_text(*args: str, workdir: str | Path = ".") -> str:
    """stdout and stderr of ``snakemake ARGS`` in ``workdir`` (a clear error if it fails)."""
    cmd = ["snakemake", *args]
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        raise RuntimeError(f"`{' '.join(cmd)}` failed in {workdir}:\n{proc.stderr[-2000:]}")
    return proc.stdout + proc.stderr


def outputs_markdown(workdir: str | Path = ".", methods: Iterable[str] = ()) -> str:
    """The index as a markdown table, from the workflow in ``workdir`` (``methods``: the
    config's, whose rules and folders it writes as ``{method}``)."""
    docs = rule_docs(snakemake_text("--list-rules", workdir=workdir))
    jobs = parse_jobs(snakemake_text("-n", "--forceall", "--verbose", "--cores", "2",
                                     workdir=workdir))
    lines = ["| rule | writes | what it holds |", "|---|---|---|"]
    for rule, paths, doc in index(jobs, docs, methods):
        files = "<br>".join(f"`{p}`" for p in paths)
        lines.append(f"| {rule} | {files} | {doc.replace('|', '/')} |")
    return "\n".join(lines)

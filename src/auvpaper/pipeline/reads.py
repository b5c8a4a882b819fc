"""What each job reads of the configuration, declared once (docs/pipeline.md, "Rerun triggers").

Every workflow script is an entry point named after its file (``train_run``), or after its file
and a method kind where kinds read different sections (``train_run:magail``). ``READS``, loaded
from the package's ``resources/reads.yaml`` (where the syntax of a path is), lists the config
paths each reads. A rule takes ``declared(entry, config, ...)`` as its ``reads`` param, so
that editing any of those keys reruns it (Snakemake's params trigger) and editing any other
key does not. A variant shares a nominal training job whose declared reads are the nominal's
(auvpaper.pipeline.derived.shared_training). With ``AUVPAPER_CHECK_READS=1`` in the environment
every job records what it reads of its typed config and fails on a path it did not declare
(``job_config``); the test suite's pipelines set it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import re
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import yaml

from auvpaper import config as config_module
from auvpaper.config import (
    ENVIRONMENT_SECTIONS,
    Config,
    ConfigError,
    from_dict,
    lookup,
    resource_path,
)
from auvpaper.config_sections import Named
from auvpaper.io import redirect_output

CHECK_ENV = "AUVPAPER_CHECK_READS"
CHECKED = "config reads checked"  # the line a checked job writes to its log

TABLE_PATH = resource_path("reads.yaml")
# every job that rolls the environment out reads them; the 3-D task's section only while it is
# on (a planar job reads three_d.enabled alone: a 3-D study's edit reruns no planar job), and
# of it the predecessor's delayed depth only where the world delays or loses the position (at
# neither nothing is delayed: its edit reruns the jobs that delay, the delay sweep's)
DELAYED_DEPTH = ("three_d.enabled=>world.delay_s=>three_d.delay_depth",
                 "three_d.enabled=>world.packet_loss=>three_d.delay_depth")
ENVIRONMENT = tuple(p for s in ENVIRONMENT_SECTIONS for p in (
    (s,) if s != "three_d" else ("three_d.enabled=>three_d!delay_depth", *DELAYED_DEPTH)))
# The environment the training chain sees: of the tasks only the one it trains on
# (training.task; a 3-D task's layout is in the three_d section), so that a layout seen only in
# evaluation (the dense closure) retrains nothing.
TRAINING_ENVIRONMENT = tuple(p for s in ENVIRONMENT for p in (
    (s,) if s != "tasks" else ("training.task", "tasks[training.task]?")))


def _expand(paths: list[str], groups: dict[str, list[str]], where: str,
            seen: tuple[str, ...] = ()) -> tuple[str, ...]:
    out: list[str] = []
    for path in paths:
        if not isinstance(path, str):
            raise ConfigError(f"{TABLE_PATH}: {where}: {path!r} is not a path")
        if not path.startswith("@"):
            out.append(path)
            continue
        name = path[1:]
        if name not in groups or name in seen:
            raise ConfigError(f"{TABLE_PATH}: {where}: unknown or circular group {path!r}; "
                              f"known: {', '.join('@' + g for g in groups)}")
        out.extend(_expand(groups[name], groups, where, (*seen, name)))
    return tuple(out)


def load_table(path: Path = TABLE_PATH) -> dict[str, tuple[str, ...]]:
    """The declared reads of every entry point, from ``path`` (resources/reads.yaml): data,
    not code, so that editing it reruns the rules whose entries change and no other."""
    data = yaml.safe_load(Path(path).read_text())
    groups = {"environment": list(ENVIRONMENT),
              "training_environment": list(TRAINING_ENVIRONMENT), **data["groups"]}
    return {entry: _expand(paths, groups, f"entry {entry}")
            for entry, paths in data["entries"].items()}


READS: dict[str, tuple[str, ...]] = load_table()
_REFERENCE = re.compile(r"\[([a-z0-9_.]+)\]")  # ``[key.path]``: the name held at that path


def resolve(template: str, config: Mapping[str, Any], entry: str = "", **names: str) -> str:
    """The dotted config path ``template`` names in ``config`` (rule names ``names``)."""
    try:
        path = template.rstrip("?").format(**names)
    except KeyError as exc:
        raise ConfigError(f"reads of {entry}: path {template!r} needs the name {exc} from its "
                          "rule") from None
    return _REFERENCE.sub(lambda m: "." + str(lookup(config, m.group(1))), path)


def declared(entry: str, config: Mapping[str, Any], **names: str) -> dict[str, Any]:
    """What ``entry`` reads of ``config`` (a raw config dict), path by path: a rule's ``reads``
    param (its rerun trigger) and what its job may read."""
    if entry not in READS:
        raise ConfigError(f"no declared reads for entry point {entry!r} "
                          "(auvpaper.pipeline.reads.READS)")
    out: dict[str, Any] = {}
    for template in READS[entry]:
        *conditions, template = template.split("=>")
        if not _hold(conditions, config, out):
            continue
        path = template
        try:
            path = resolve(template, config, entry, **names)
            out[path] = _value(config, path)
        except KeyError as exc:
            if not template.endswith("?"):
                raise ConfigError(f"reads of {entry}: path {template!r} names config key {exc},"
                                  " which the config does not have") from None
            out[path.rstrip("?").format(**names)] = None  # absent: by its resolved path
    return out


def _hold(conditions: list[str], config: Mapping[str, Any], out: dict[str, Any]) -> bool:
    """``a=>b=>path``: each condition is read (into ``out``) while those before it hold, and
    ``path`` only while all of them do."""
    for when in conditions:
        out[when] = lookup(config, when)
        if not out[when]:
            return False
    return True


def _value(config: Mapping[str, Any], path: str) -> Any:
    """The config's value at ``path``; ``section!key,...``: the section without those keys."""
    section, _, excluded = path.partition("!")
    value = lookup(config, section)
    if not excluded:
        return value
    return {k: v for k, v in value.items() if k not in excluded.split(",")}


def entry_of(script: str, config: Mapping[str, Any], method: str | None = None) -> str:
    """The entry point of a job of ``script`` (by the method's kind where kinds differ)."""
    if method is not None and f"{script}:{config['methods'][method]['kind']}" in READS:
        return f"{script}:{config['methods'][method]['kind']}"
    return script


def covers(declared_paths: set[str] | list[str], path: str) -> bool:
    """Whether reading ``path`` is declared: it or a section holding it is listed (a section
    ``s!k,...`` holds every key of ``s`` but ``k``, ...)."""
    return any(_covered(d, path) for d in declared_paths)


def _covered(declared_path: str, path: str) -> bool:
    section, _, excluded = declared_path.partition("!")
    if not path.startswith(section + ".") and path != section:
        return False
    if not excluded:
        return True
    return path != section and path[len(section) + 1:].split(".")[0] not in excluded.split(",")


# --------------------------------------------------------------------------- recording


class _Recorder:
    """The paths read of every config built while it is active (one job's)."""

    def __init__(self) -> None:
        self.paths: dict[str, str] = {}  # path -> where it was first read
        self.on = False  # off while copying (a dataclass's __post_init__ reads its fields)
        self._classes: dict[tuple[type, str], type] = {}

    def add(self, path: str) -> None:
        """Record a read of ``path``, with the package line that first read it."""
        if path not in self.paths:
            self.paths[path] = _first_package_frame()

    def copy(self, config: Config) -> Config:
        """A recording copy of a whole ``config``."""
        on, self.on = self.on, False
        try:
            return self.wrap(config, "")
        finally:
            self.on = on

    def wrap(self, value: Any, path: str) -> Any:
        """``value`` (a config or part of one at ``path``) as a copy that records reads."""
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            cls = self._class(type(value), path)
            kwargs = {f.name: (object.__getattribute__(value, f.name) if f.name in _NOT_READS
                               else self.wrap(object.__getattribute__(value, f.name),
                                              f"{path}.{f.name}".lstrip(".")))
                      for f in dataclasses.fields(value) if f.init}
            return cls(**kwargs)
        if isinstance(value, Mapping) and not isinstance(value, _RecordingMapping):
            items = {k: self.wrap(v, f"{path}.{k}") for k, v in dict.items(value)} \
                if isinstance(value, dict) else {k: self.wrap(v, f"{path}.{k}")
                                                 for k, v in value.items()}
            return _RecordingMapping(items, value, path, self)
        return value

    def _class(self, base: type, path: str) -> type:
        key = (base, path)
        if key not in self._classes:
            recorder = self

            def __getattribute__(obj, name, _path=path, _base=base):
                value = object.__getattribute__(obj, name)
                if recorder.on and name in _base.__dataclass_fields__ \
                        and name not in _NOT_READS and _is_leaf(value) \
                        and sys._getframe(1).f_code is not _REPLACE_CODE:
                    recorder.add(f"{_path}.{name}".lstrip("."))
                return value

            self._classes[key] = type(base.__name__, (base,), {
                "__getattribute__": __getattribute__, "__module__": base.__module__})
        return self._classes[key]


_REPLACE_CODE = dataclasses.replace.__code__  # copying fields is no read of them
# Config fields that are no config keys: where it came from, and the raw merged dict that a
# derived config is built from (``from_dict`` again, whose typed reads are recorded)
_NOT_READS = ("source", "merged")


_NOT_CALLERS = (__file__, sys.modules[Config.__module__].__file__)


def _first_package_frame() -> str:
    """Where the package (or a workflow script) read the config: the innermost caller outside
    this module and the config's own (a property such as ``Config.agents``), as file:line."""
    frame = sys._getframe(2)
    while frame is not None and frame.f_code.co_filename in _NOT_CALLERS:
        frame = frame.f_back
    if frame is None:
        return "?"
    return f"{os.path.relpath(frame.f_code.co_filename)}:{frame.f_lineno}"


def _is_leaf(value: Any) -> bool:
    return not (dataclasses.is_dataclass(value) or isinstance(value, _RecordingMapping))


class _RecordingMapping(Named):
    """A section of named entries that records reading its names (iteration, length) as
    reading the whole section, and an entry (or whether it exists) by its path."""

    def __init__(self, items: dict, original: Mapping, path: str, recorder: _Recorder) -> None:
        dict.__init__(self, items)
        self.key = getattr(original, "key", path)
        self.source = getattr(original, "source", "config")
        self._path, self._recorder = path, recorder

    def _names(self) -> None:
        if self._recorder.on:
            self._recorder.add(self._path)

    def _entry(self, name) -> None:  # whether entry ``name`` exists: a read of that entry
        if self._recorder.on:
            self._recorder.add(f"{self._path}.{name}")

    def __getitem__(self, name):
        value = super().__getitem__(name)
        if self._recorder.on and _is_leaf(value):
            self._recorder.add(f"{self._path}.{name}")
        return value

    def get(self, name, default=None):
        return self[name] if dict.__contains__(self, name) else (self._entry(name) or default)

    def __iter__(self):
        self._names()
        return super().__iter__()

    def __len__(self):
        self._names()
        return super().__len__()

    def __contains__(self, name):
        self._entry(name)
        return super().__contains__(name)

    def keys(self):
        self._names()
        return super().keys()

    def items(self):
        self._names()
        return super().items()

    def values(self):
        self._names()
        return super().values()


def recording(config: Config) -> tuple[Config, dict[str, str]]:
    """A copy of ``config`` that records the paths read of it, and the dict it records them
    into (path -> the file:line that first read it);
    every config built with ``from_dict`` while that copy lives records into the same set
    (a config derived from it: a robustness world, a column of other length)."""
    recorder = _Recorder()
    config_module.BUILD_HOOKS.append(recorder.copy)
    copy = recorder.copy(config)
    recorder.on = True
    return copy, recorder.paths


def undeclared(paths: dict[str, str] | set[str], declared_paths: list[str]) -> list[str]:
    """The recorded ``paths`` no declared path covers, sorted."""
    return sorted(p for p in paths if not covers(declared_paths, p))


@contextlib.contextmanager
def job_config(snakemake: Any) -> Iterator[Config]:
    """A workflow script's job: the garbage collector back on (``auvpaper.pipeline.start``),
    its output sent to its log, its typed config; with
    ``AUVPAPER_CHECK_READS=1``, the config records what the job reads and the job fails at the
    end on any path its rule's ``reads`` param does not declare."""
    log = snakemake.log[0] if len(snakemake.log) else None
    start = sys.modules.get("auvpaper.pipeline.start")  # the script's first import
    if start is not None:
        start.resume_collection()
    with redirect_output(log):
        config = from_dict(snakemake.config, source="snakemake config")
        if os.environ.get(CHECK_ENV) != "1":
            yield config
            return
        declared_paths = list(snakemake.params.reads)
        config, paths = recording(config)
        try:
            yield config
        finally:
            config_module.BUILD_HOOKS.clear()
        missing = undeclared(paths, declared_paths)
        print(f"{CHECKED}: {len(paths)} paths read, {len(missing)} undeclared")
        if missing:
            raise ConfigError(f"rule {snakemake.rule} read config paths it does not declare: "
                              + ", ".join(f"{p} (first at {paths[p]})" for p in missing)
                              + "; add them to its entry in "
                              "auvpaper.pipeline.reads.READS (they are its rerun triggers)")

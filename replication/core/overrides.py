"""Your own variant: config files (TOML) and ``--set section.field=VALUE`` overrides, parsed with
each field's type and validated by the config (a wrong name or value is a ``ConfigError``)."""
from __future__ import annotations

import dataclasses
import functools
import itertools
import typing
from pathlib import Path

from .config import ConfigError, ReplicationConfig, override
from .settings import FALSE, TRUE

MAX_CONFIG_BYTES = 1_000_000
MAX_SWEEP_COMBINATIONS = 10_000  # refused even with --yes: the grid alone would not fit a day


@functools.lru_cache(maxsize=None)  # only known sections get in (an unknown one raises)
def _section_hints(section: str) -> dict:
    """The field types of config section ``section`` (a sweep parses each value of each field)."""
    cfg = ReplicationConfig()
    if not hasattr(cfg, section):
        raise ConfigError(f"unknown config section {section!r}: use one of "
                          f"{', '.join(f.name for f in dataclasses.fields(cfg))}")
    return typing.get_type_hints(type(getattr(cfg, section)))


def _field_type(section: str, name: str):
    hints = _section_hints(section)
    if name not in hints or name == "name":
        raise ConfigError(f"unknown field {section}.{name}: use one of "
                          f"{', '.join(sorted(n for n in hints if n != 'name'))}")
    return hints[name]


def parse_value(key: str, text: str):
    """``text`` as the type of config field ``key`` (``section.field``)."""
    if "." not in key:
        raise ConfigError(f"--set {key}: write section.field=VALUE, e.g. reach.hidden_units=5")
    section, name = key.split(".", 1)
    t = _field_type(section, name)
    s = text.strip()
    if t is bool:
        if s.lower() in TRUE:
            return True
        if s.lower() in FALSE:
            return False
        raise ConfigError(f"{key} = {text!r} is not allowed: give true or false")
    if t is int:
        try:
            return int(s)
        except ValueError:
            raise ConfigError(f"{key} = {text!r} is not allowed: give a whole number") from None
    if t is float or t == (float | None):
        if t != float and s.lower() in ("none", "null", ""):
            return None
        try:
            return float(s)
        except ValueError:
            raise ConfigError(f"{key} = {text!r} is not allowed: give a number") from None
    if typing.get_origin(t) is tuple:
        try:
            return tuple(float(x) for x in s.strip("()[]").split(",") if x.strip())
        except ValueError:
            raise ConfigError(f"{key} = {text!r} is not allowed: give numbers separated by commas") from None
    return s


def parse_sets(items) -> dict:
    """``["reach.hidden_units=5", ...]`` -> ``{"reach.hidden_units": 5, ...}``."""
    out = {}
    for item in items or ():
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: write section.field=VALUE")
        k, v = item.split("=", 1)
        out[k.strip()] = parse_value(k.strip(), v)
    return out


def load_toml(path) -> dict:
    """A TOML config file with sections and fields as in ``ReplicationConfig`` -> dotted overrides."""
    import tomllib

    p = Path(path)
    if not p.is_file():  # a folder, a FIFO (would hang) or nothing
        raise ConfigError(f"--config {p}: no such file (or not a regular file); give a TOML file")
    if p.stat().st_size > MAX_CONFIG_BYTES:
        raise ConfigError(f"--config {p}: {p.stat().st_size:,} bytes; a config file is at most "
                          f"{MAX_CONFIG_BYTES:,} bytes")
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise ConfigError(f"--config {p}: not UTF-8 text (byte {exc.start}); save it as UTF-8") from None
    except (OSError, tomllib.TOMLDecodeError, RecursionError) as exc:
        raise ConfigError(f"--config {p}: not a readable TOML config ({exc})") from None
    out = {}
    for section, fields in doc.items():
        if not isinstance(fields, dict):
            raise ConfigError(f"{p}: '{section}' must be a [section] of fields, e.g. [reach]")
        for name, value in fields.items():
            key = f"{section}.{name}"
            _field_type(section, name)
            out[key] = tuple(value) if isinstance(value, list) else value
    return out


def build_config(config_file=None, sets=()) -> ReplicationConfig:
    """The defaults, then the file's values, then ``--set`` overrides; validated."""
    changes = {}
    if config_file:
        changes.update(load_toml(config_file))
    changes.update(parse_sets(sets))
    return override(ReplicationConfig(), **changes) if changes else ReplicationConfig()


def sweep_grid(sets, base: ReplicationConfig | None = None) -> list[dict]:
    """``--set a=1,2 --set b=x`` -> every combination, as dotted overrides.

    The grid's size is checked before it is built (at most :data:`MAX_SWEEP_COMBINATIONS`), a
    field given twice is refused, and with ``base`` every combination is validated as a config
    (the error names the combination) -- all before any run starts."""
    axes = []
    for item in sets or ():
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: write section.field=VALUE[,VALUE...]")
        k, v = item.split("=", 1)
        k = k.strip()
        if any(a[0][0] == k for a in axes if a):
            raise ConfigError(f"--set {k}: given twice; give every value once, e.g. --set {k}=1,2")
        t = _field_type(*k.split(".", 1)) if "." in k else None
        values = [v] if typing.get_origin(t) is tuple else v.split(",")
        if len(values) > MAX_SWEEP_COMBINATIONS:
            raise ConfigError(f"--set {k}: {len(values):,} values; a sweep takes at most "
                              f"{MAX_SWEEP_COMBINATIONS:,} combinations")
        axes.append([(k, parse_value(k, x)) for x in values])
    n = 1
    for a in axes:
        n *= len(a)
    if n > MAX_SWEEP_COMBINATIONS:
        raise ConfigError(f"--set: {n:,} combinations ({' x '.join(str(len(a)) for a in axes)}); a sweep "
                          f"takes at most {MAX_SWEEP_COMBINATIONS:,}: sweep fewer values or fewer fields")
    grid = [dict(combo) for combo in itertools.product(*axes)]
    if base is not None:
        for combo in grid:
            try:
                override(base, **combo)
            except ConfigError as exc:
                raise ConfigError(f"sweep combination {_describe(combo)}: {exc}") from None
    return grid


def _describe(combo: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in combo.items())


def sweep_size(grid: list[dict], base: ReplicationConfig, n_seeds: int) -> dict:
    """How big a sweep is: its configurations (the base included), trained runs (x seeds) and
    training steps (each run's Exp. 1 and Exp. 2 steps)."""
    cfgs = [base] + [override(base, **c) for c in grid]
    steps = sum(c.training.reach_steps + c.training.exp2_steps for c in cfgs) * n_seeds
    return {"configs": len(cfgs), "runs": len(cfgs) * n_seeds, "training_steps": steps}


def config_rows(cfg: ReplicationConfig, only_changed: bool = False) -> list[dict]:
    """Every field: value, default and provenance (paper § / NAO doc / OPEN)."""
    base = ReplicationConfig()
    rows = []
    for sec in dataclasses.fields(cfg):
        sub, bsub = getattr(cfg, sec.name), getattr(base, sec.name)
        for f in dataclasses.fields(sub):
            if f.name == "name":
                continue
            v, d = getattr(sub, f.name), getattr(bsub, f.name)
            if only_changed and v == d:
                continue
            rows.append({"field": f"{sec.name}.{f.name}", "value": v, "default": d,
                         "source": f.metadata.get("source", "")})
    return rows

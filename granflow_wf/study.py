"""The study as the config defines it: every run of the chosen profile, as validated params.

``config/config.yaml`` names a profile (``paper`` or ``smoke``). A profile has ``runs``: for each
geometry, ``fixed`` settings and a ``sweep`` of lists whose product gives the runs; and
``validation``: state points to run on both engines, once a seed. Every run is parsed by its
params class here, before Snakemake starts any job, so a bad value stops the study with a
message that names the profile, the geometry and the key.
"""
from __future__ import annotations

import itertools
import math
import re
from pathlib import Path

import yaml

from . import model
from .engine.mpi import usable_cores
from .geometries import GEOMETRIES, geometry_class
from .params import ParamError, Params, deck_engine

#: the shape of the config (each value is checked by its geometry's class): package data, so that
#: an installed granflow validates a config as a checkout does
SCHEMA = Path(__file__).resolve().parent / "config.schema.yaml"


def validate(config: dict) -> None:
    """Check the config's shape against the schema, whose list of geometries is the registry's;
    the error it reports names where in the config it is."""
    import jsonschema

    schema = yaml.safe_load(SCHEMA.read_text())
    schema["$defs"]["geometry"]["enum"] = list(GEOMETRIES)
    schema["$defs"]["ranks"]["maximum"] = max_ranks(config)
    # the most relevant error, from inside a oneOf (a block, or a list of blocks) when there is
    # one: the schema's "is not valid under any of the given schemas" would name no key
    error = jsonschema.exceptions.best_match(jsonschema.Draft202012Validator(schema).iter_errors(config))
    if error is not None:
        where = "/".join(str(k) for k in error.absolute_path) or "the top level"
        raise ParamError(f"config, at {where}: {error.message}")
    # JSON numbers include NaN and the infinities, which no minimum refuses
    for where, value in _numbers(config):
        if not math.isfinite(value):
            raise ParamError(f"config, at {where}: {value!r} is not a finite number")


#: what YAML 1.1 (PyYAML, Snakemake's reader) turns into a number that nobody wrote: 0150 is
#: octal 104, 0x1F is 31, 1:30 is sexagesimal 90, 1_000 drops its underscore
_YAML11_NUMBER = re.compile(r"[-+]?(0[0-7_]+|0o[0-7_]+|0x[0-9a-fA-F_]+|0b[01_]+|[0-9][0-9_]*(:[0-5]?[0-9])+(\.[0-9_]*)?"
                            r"|[0-9]*_[0-9_]*(\.[0-9_]*)?)")


def check_config_files(paths: list) -> None:
    """Refuse a config file that says something other than it seems to: a key given twice in
    one mapping (YAML keeps the last without a word: ``profile: smoke`` then ``profile: paper``
    plans the paper's study), or an unquoted number in a YAML 1.1 form (octal, hex, binary,
    sexagesimal, underscores), which YAML reads as another number than the one it looks like.
    Run after ``validate``: the schema has refused whatever the config may not hold, and each
    node is read once, however many aliases point at it (an alias bomb is a few nodes)."""
    for path in paths:
        try:
            tree = yaml.compose(Path(path).read_text(), Loader=yaml.SafeLoader)
        except (OSError, yaml.YAMLError):
            continue  # Snakemake has read it; its own errors say what is wrong
        for where, node in _nodes(tree):
            if isinstance(node, yaml.MappingNode):
                seen = {}
                for key, _ in node.value:
                    if key.value in seen:
                        raise ParamError(f"config file {path}, at {where or 'the top level'}: the key {key.value!r} "
                                         f"is given twice (lines {seen[key.value]} and {key.start_mark.line + 1}); "
                                         "YAML would keep the last without a word: give it once")
                    seen[key.value] = key.start_mark.line + 1
            elif isinstance(node, yaml.ScalarNode) and node.style is None and _YAML11_NUMBER.fullmatch(node.value):
                raise ParamError(f"config file {path}, at {where}: {node.value!r} would be read as the number "
                                 f"{yaml.safe_load(node.value)!r}; write the number in decimal (or quote it if it is "
                                 "text)")


def _nodes(node, where: str = "", seen: set | None = None):
    """(path, node) of every node under a composed YAML node, each once: a node that aliases
    share is walked at its first path only."""
    seen = set() if seen is None else seen
    if id(node) in seen:
        return
    seen.add(id(node))
    yield where, node
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            yield from _nodes(value, f"{where}/{key.value}" if where else str(key.value), seen)
    elif isinstance(node, yaml.SequenceNode):
        for k, value in enumerate(node.value):
            yield from _nodes(value, f"{where}/{k}", seen)


def max_ranks(config: dict) -> int:
    """The most MPI ranks a run may ask for: the config's ``max_ranks``, or the cores this
    machine gives the process (``--config max_ranks=abc`` is text: refused here, before it is
    used as a number). The simulate rule hands it to ``granflow run --max-ranks``."""
    value = config.get("max_ranks")
    if value is None:
        return usable_cores()
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ParamError(f"config: max_ranks = {value!r} is not allowed: max_ranks must be a whole number ≥ 1, the "
                         "most MPI ranks a run may ask for (default: this machine's cores)")
    return value


def _numbers(x, where: str = ""):
    if isinstance(x, dict):
        for k, v in x.items():
            yield from _numbers(v, f"{where}/{k}" if where else str(k))
    elif isinstance(x, list):
        for k, v in enumerate(x):
            yield from _numbers(v, f"{where}/{k}")
    elif isinstance(x, float):
        yield where, x


def _profile(config: dict) -> tuple[str, dict]:
    """The profile's name and its entries; a profile that ``extends`` another takes that one's
    entries where it gives none of its own."""
    name = config["profile"]
    profiles = config["profiles"]
    if name not in profiles:
        raise ParamError(f"profile = {name!r} is not defined: choose one of {', '.join(profiles)}")
    spec, seen = dict(profiles[name]), [name]
    while "extends" in spec:
        base = spec.pop("extends")
        if base in seen:
            raise ParamError(f"config profile {seen[-1]!r}: extends = {base!r} is not allowed: the profiles extend "
                             f"each other in a circle ({' -> '.join([*seen, base])}); one of them must extend none")
        if base not in profiles:
            raise ParamError(f"config profile {seen[-1]!r}: extends = {base!r} is not allowed: it must name another "
                             f"profile ({', '.join(p for p in profiles if p not in seen)})")
        seen.append(base)
        spec = {**profiles[base], **spec}
    return name, spec


def _parse(cls, settings: dict, where: str) -> Params:
    try:
        return cls.parse(settings)
    except ParamError as err:
        raise ParamError(f"config {where}: {err}") from None


def engine(config: dict) -> str:
    """The engine of the whole study (``engine:`` beside ``profile:``): lammps unless told; a
    block's ``fixed`` or ``sweep`` may still choose another for its runs."""
    return config.get("engine", "lammps")


def root(config: dict) -> str:
    """Where a profile writes: ``results/PROFILE``, or ``results/PROFILE-ENGINE`` for a study on
    another engine, so that its runs never mix with LAMMPS's."""
    return f"results/{config['profile']}" + ("" if engine(config) == "lammps" else f"-{engine(config)}")


#: the most runs one block of a profile may plan (its sweeps' product times its realisations):
#: the precise profile plans 810 in all; a typo in a sweep would plan millions before any is checked
MAX_BLOCK_RUNS = 10_000


def _expand(config: dict, section: str = "runs"):
    """Every run of the profile's ``section`` (``runs``, or a side study's) as (key, params,
    block), in the config's order."""
    profile, spec = _profile(config)
    study_engine = {} if engine(config) == "lammps" else {"engine": engine(config)}
    # the profile's time step is a default too (a block's own dt wins)
    study_engine.update(time_step(spec))
    seen: set[str] = set()
    for geometry, blocks in (spec.get(section) or {}).items():
        cls = geometry_class(geometry)
        # a geometry holds one block of fixed settings and sweeps, or a list of them
        for g in blocks if isinstance(blocks, list) else [blocks]:
            sweep = g.get("sweep") or {}
            # the study's engine is a default: a block's fixed or sweep overrides it
            fixed = {**{k: v for k, v in study_engine.items() if k not in sweep}, **(g.get("fixed") or {})}
            if both := sorted(set(fixed) & set(sweep)):
                raise ParamError(f"config profile {profile!r}, {geometry}: {', '.join(both)} is both fixed and swept; "
                                 "give it in one of the two")
            keys = tuple(sweep)
            # a profile's realisations are the least that each of its blocks gets
            realisations = max(int(g.get("realisations", 1)), int(spec.get("realisations", 1)))
            if (planned := math.prod(len(sweep[k]) for k in keys) * realisations) > MAX_BLOCK_RUNS:
                raise ParamError(f"config profile {profile!r}, {geometry}: the sweeps of {', '.join(keys)} and "
                                 f"realisations = {realisations} plan {planned:,} runs; a block may plan at most "
                                 f"{MAX_BLOCK_RUNS:,}")
            if realisations > 1 and ("seed" in sweep):
                raise ParamError(f"config profile {profile!r}, {geometry}: realisations and a sweep of seed both "
                                 "choose the seeds; give one of the two")
            for combo in itertools.product(*(sweep[k] for k in keys)):
                base = _parse(cls, {**fixed, **dict(zip(keys, combo))}, f"profile {profile!r}, {geometry}")
                for p in realisations_of(base, realisations):
                    # the first realisation keeps the block's seed and its name; the others add theirs
                    extra = keys + (("seed",) if p.seed != base.seed else ())
                    # a side study's runs share their state points, and often a study run's name:
                    # its names carry a hash of every field that is not a default
                    name = p.name(extra=extra) if section == "runs" else f"{section}_{p.unique_name()}"
                    key = f"{geometry}/{name}"
                    if key in seen:
                        raise ParamError(f"config profile {profile!r}, {geometry}: two runs are both named {key}; "
                                         "sweep the key that tells them apart, so that it joins the name")
                    seen.add(key)
                    yield key, p, g


def time_step(spec: dict, factor: float | None = None) -> dict:
    """The settings of a profile's time step: ``dt_factor`` times the paper's dt (none when it
    is 1, so that a run at the paper's dt keeps its name and its deck)."""
    factor = float(spec.get("dt_factor", 1)) if factor is None else factor
    return {} if factor == 1 else {"dt": model.DT_PAPER * factor}


#: the largest seed a run takes (Params.seed's bound: LAMMPS's and numpy's seeds are 32-bit)
MAX_SEED = 2**31 - 1


def realisations_of(p: Params, n: int) -> list[Params]:
    """``n`` independent realisations of a state point: the seeds p.seed, p.seed + 1, ...; each
    starts from its own initial velocities and so, through its own settling, its own packing."""
    if p.seed + n - 1 > MAX_SEED:
        raise ParamError(f"seed = {p.seed} with realisations = {n} is not allowed: the realisations take the seeds "
                         f"{p.seed} to {p.seed + n - 1}, and a seed must be at most {MAX_SEED}; choose a smaller seed")
    return [p.replace(seed=p.seed + k) for k in range(n)]


def runs(config: dict) -> dict[str, Params]:
    """``{"couette/e0.92_P24_U10": Couette(...), ...}`` for the config's profile."""
    return {key: p for key, p, _ in _expand(config)}


#: the side studies, each a section of a profile shaped like ``runs`` whose runs only its own
#: table and figure read: the wall study (``walls``: each wall design at the state points where
#: the walls are judged), the polydispersity study (``polydisperse``: grains of unequal size) and
#: the spring scan (``spring``: the stick-slip cell with other springs)
SIDE_STUDIES = ("walls", "polydisperse", "spring")


def side_study(config: dict, section: str) -> dict[str, Params]:
    """A side study's runs. A run with the same settings as one of the study's keeps the study's
    name, so that it is simulated once and read by both (the polydispersity study's δ = 0 runs
    are the paper's)."""
    own = {p: key for key, p in runs(config).items()}
    return {own.get(p, key): p for key, p, _ in _expand(config, section)}


def ranks(config: dict) -> dict[str, int]:
    """The MPI ranks of each run: its block's ``ranks``, 1 by default."""
    return {key: int(block.get("ranks", 1)) for section in (*SIDE_STUDIES, "runs")
            for key, _, block in _expand(config, section)}


def packing_key(p: Params) -> str:
    return f"{p.geometry}/{p.packing_name()}"


def packings(runs: dict[str, Params]) -> dict[str, Params]:
    """The settled packings the runs share, each a settle-only run done once: runs that differ
    only in what happens after the settling (U, the stage, the angles) start from the same one."""
    return {packing_key(p): p.packing() for p in runs.values()}


#: the engines of a validation block unless it names them: LAMMPS and the reference DEM
VALIDATION_ENGINES = ("lammps", "reference")


def validation(config: dict) -> dict[str, dict]:
    """``{"couette": {"runs": {"lammps/seed1": Couette(...), ...}, "t_steady": 10.0, ...}}``: each
    seed on each of the block's ``engines``. The reference DEM runs a LAMMPS deck's directory."""
    profile, spec = _profile(config)
    out = {}
    for geometry, v in (spec.get("validation") or {}).items():
        cls = geometry_class(geometry)
        where = f"profile {profile!r}, validation {geometry}"
        base = _parse(cls, v.get("fixed") or {}, where)
        engines = tuple(v.get("engines", VALIDATION_ENGINES))
        runs = {f"{e}/seed{s}": _parse(cls, {**(v.get("fixed") or {}), "seed": s,
                                            "engine": deck_engine(e)}, where)
                for e in engines for s in v["seeds"]}
        out[geometry] = dict(runs=runs, t_steady=float(v["t_steady"]), errors=v["errors"], base=base)
    return out


def mpi_check(config: dict) -> dict:
    """The state point run once for each number of MPI ranks, from one shared packing, to show
    that the ranks change the trajectory but not the statistics: ``{"runs": {key: params},
    "ranks": {key: n}, "t_steady": ..., "base": params}`` (empty runs if the profile has none)."""
    profile, spec = _profile(config)
    check = spec.get("mpi_check")
    if not check:
        return dict(runs={}, ranks={}, t_steady=0.0, base=None)
    geometry = check["geometry"]
    base = _parse(geometry_class(geometry), check.get("fixed") or {}, f"profile {profile!r}, mpi_check")
    keys = {f"{geometry}/{base.name(extra=('N', 'L'))}_ranks{n}": n for n in check["ranks"]}
    return dict(runs={k: base for k in keys}, ranks=keys, t_steady=float(check["t_steady"]), base=base)


def dt_check(config: dict) -> dict:
    """The profile's own check of its time step: one state point at the paper's dt and at the
    profile's (``dt_factor`` times it), each over ``seeds``, compared as statistics (a larger
    step changes the trajectory, and must not change the numbers): ``{"runs": {key: params},
    "dt": {key: factor}, "t_steady": ..., "errors": ..., "factor": ..., "base": params}``; no
    runs when the profile has no check or runs at the paper's dt."""
    profile, spec = _profile(config)
    check, factor = spec.get("dt_check"), float(spec.get("dt_factor", 1))
    if factor != 1 and not check:
        raise ParamError(f"config profile {profile!r}: dt_factor = {factor:g} needs a dt_check, the state point whose "
                         "numbers are compared at the paper's dt and at the profile's")
    if factor == 1:
        return dict(runs={}, dt={}, t_steady=0.0, errors="blocks", factor=factor, base=None)
    geometry = check["geometry"]
    where = f"profile {profile!r}, dt_check"
    base = _parse(geometry_class(geometry), check.get("fixed") or {}, where)
    runs, dt = {}, {}
    for f in (1.0, factor):
        for seed in check["seeds"]:
            p = _parse(geometry_class(geometry), {**(check.get("fixed") or {}), **time_step(spec, f), "seed": seed},
                       where)
            key = f"{geometry}/{base.name(extra=('N', 'L'))}_dt{f:g}_seed{seed}"
            runs[key], dt[key] = p, f
    return dict(runs=runs, dt=dt, t_steady=float(check["t_steady"]), errors=check.get("errors", "blocks"),
                factor=factor, base=base)


def figures(config: dict) -> dict:
    """The runs each figure shows (a name or a list of names), checked to be runs of the profile,
    and the selections of the figures that show a set of runs (a mapping)."""
    profile, spec = _profile(config)
    figs = spec.get("figures") or {}
    known = runs(config)
    for fig, names in figs.items():
        if isinstance(names, dict):
            continue
        for name in [names] if isinstance(names, str) else names:
            if name not in known:
                raise ParamError(f"config profile {profile!r}, figures: {fig} = {name!r} is not one of the runs: "
                                 f"{', '.join(known)}")
    return figs

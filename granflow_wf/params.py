"""The field machinery of the parameter sets, and the bases that the geometries share.

Every value that reaches a deck passes through here: it is parsed from text (config or
``--set KEY=VALUE``), checked against the range or the fixed set of choices that its field
declares, and only then turned into numbers for the templates. A bad value raises
:class:`ParamError`, which names the key, the value given and what is allowed.

A geometry is a folder of ``granflow_wf/geometries``: a dataclass that subclasses one of the
bases here and names itself with the class variable ``geometry`` (defining it registers it), its
deck template, its analysis, figures and rows against the paper. The class declares everything
the rest of granflow asks of a geometry: its template, its initial configuration, its species,
the time series its deck writes, whether it writes restart files, and the files its analysis
writes.

The bases: ``Params`` (Eq. (1) and the run control), ``Grains`` (grains of one or several sizes
that settle, with time series, dumps and restarts, in a container of the geometry's own),
``Walls`` (the planar slab: periodic along x on a bottom wall of grains) and ``Cell`` (the
sheared cells: a top wall under a load).
"""
from __future__ import annotations

import dataclasses
import difflib
import hashlib
import importlib
import json
import math
import re
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from . import build, model


class ParamError(ValueError):
    """A parameter that is unknown, malformed or out of range."""


def _f(default, doc, *, lo=None, hi=None, lo_open=False, hi_open=False, choices=None, unit=""):
    """A parameter field: its default, its meaning and what values it allows."""
    return field(
        default=default,
        metadata=dict(doc=doc, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, choices=choices, unit=unit),
    )


def _allowed(meta) -> str:
    if meta["choices"] is not None:
        return "one of " + ", ".join(repr(c) for c in meta["choices"])
    parts = []
    if meta["lo"] is not None:
        parts.append(f"{'>' if meta['lo_open'] else '≥'} {meta['lo']:g}")
    if meta["hi"] is not None:
        parts.append(f"{'<' if meta['hi_open'] else '≤'} {meta['hi']:g}")
    return " and ".join(parts) if parts else "any finite number"


_TOKEN = re.compile(r"[A-Za-z0-9_]+")
#: a number as text: ASCII decimal digits, a point, an exponent (inf and nan too, which the range
#: check refuses as not finite). Python's float() also reads 1_000 and other scripts' digits
#: (１０, ٣), which a config file does not (YAML leaves them text, or check_config_files refuses
#: 1_000): the command line and the config read the same numbers
_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?|[-+]?(inf|infinity|nan)", re.ASCII | re.IGNORECASE)
#: the most steps a duration may take: LAMMPS's run command counts them in a 32-bit integer
#: (``run N`` and ``run N upto`` refuse a run of more than 2^31 - 1 steps; ``restart N``,
#: ``thermo N``, ``dump N`` and fix ave/time's N are ints). Every ``*_steps`` that a deck writes
#: is held to it, an absolute ``upto`` target too (LAMMPS would take up to 2^63 there: the bound
#: is conservative, and ~240,000 (d/g)^1/2 at the paper's dt)
MAX_STEPS = 2**31 - 1
#: how far a series' window (whole strides of steps) may be from the t_sample asked for: the
#: settling, the restarts and the checks are counted in windows, so they come out off by as much
WINDOW_TOLERANCE = 0.05
#: the unit of the fields that are durations
TIME = "(d/g)^1/2"


#: the engines a deck can be written for (granflow_wf/templates/dialects/ENGINE.j2)
DECK_ENGINES = ("lammps", "liggghts")
#: the largest size a real-valued parameter may have (the stiffest k_n is 2e5 mg/d)
MAX_MAGNITUDE = 1e12


def deck_engine(runner: str) -> str:
    """The dialect of the deck that a runner (lammps, liggghts or reference) runs: the reference
    DEM runs a LAMMPS deck's directory."""
    return "liggghts" if runner == "liggghts" else "lammps"


#: every geometry class, by name, in the order they were defined: filled as the folders of
#: ``granflow_wf.geometries`` are imported (``geometries()``)
REGISTRY: dict[str, type[Params]] = {}


def geometries() -> dict[str, type[Params]]:
    """Every geometry, by name. The geometries sit above this module (they subclass its bases), so
    it finds them by name, as plugins: importing ``granflow_wf.geometries`` imports every folder
    in it, and each geometry class registers itself as it is defined."""
    importlib.import_module(f"{__package__}.geometries")
    return REGISTRY


def geometry_class(name: str) -> type[Params]:
    """A geometry's class by its name, or a ParamError naming the geometries there are."""
    known = geometries()
    if name not in known:
        near = difflib.get_close_matches(str(name), known, n=1)
        hint = f" Did you mean {near[0]!r}?" if near else ""
        raise ParamError(f"unknown geometry {name!r}.{hint} Allowed: {', '.join(known)}")
    return known[name]


@dataclass(frozen=True)
class Params:
    """Fields every geometry shares: the contact model of Eq. (1) and the run control; and what
    a geometry declares (the class variables and methods below the fields)."""

    #: the geometry's name: the config's key and the run directories' parent; a class that sets it
    #: is registered
    geometry: ClassVar[str] = ""
    #: the time series that the deck writes, one line a window: a resumed run cuts them back to its
    #: restart's step, and a run that starts from a shared packing continues the packing's
    SERIES: ClassVar[tuple[str, ...]] = ()
    #: the deck writes restart files (and render writes resume.lammps): a killed run resumes
    RESTARTABLE: ClassVar[bool] = False
    #: the files that ``granflow analyze`` writes into the run directory, by what they hold (a
    #: geometry's numbers are its "summary"); none: no analysis
    OUTPUTS: ClassVar[dict[str, str]] = {}
    #: files the analysis writes for some runs only, beside OUTPUTS (which every run's has)
    SOMETIMES: ClassVar[tuple[str, ...]] = ()
    #: the fields whose values name a run directory, in order
    name_keys: ClassVar[tuple[str, ...]] = ()
    #: the fields that act only after the settling, with their values in a settle-only run:
    #: runs that differ in these alone start from one shared settled packing
    PROTOCOL: ClassVar[dict[str, Any]] = {}
    #: the fields that name a shared packing
    packing_keys: ClassVar[tuple[str, ...]] = ()
    #: the set-up of the reference DEM that runs this geometry (``granflow_wf.reference``: "two
    #: bodies" or "sheared slab"); None: the reference engine refuses it
    REFERENCE: ClassVar[str | None] = None

    e: float = _f(0.92, "coefficient of restitution e = e_n = e_s", lo=0.0, hi=1.0, lo_open=True, hi_open=True)
    k_n: float = _f(model.K_N, "normal stiffness k_n", lo=0.0, lo_open=True, unit="mg/d")
    mu: float = _f(model.MU, "Coulomb friction coefficient mu", lo=0.0)
    tangential: str = _f(
        "eq1",
        "tangential force: 'eq1' is Eq. (1) (viscous, capped at mu|F_n|, no history); "
        "'history' adds a tangential spring k_t (LAMMPS gran/hooke/history), not the paper's model",
        choices=("eq1", "history"),
    )
    k_t_over_k_n: float = _f(2.0 / 7.0, "tangential spring k_t / k_n, used only with tangential=history",
                             lo=0.0, lo_open=True)
    dt: float = _f(model.DT_PAPER, "time step", lo=0.0, lo_open=True, unit="(d/g)^1/2")
    seed: int = _f(12345, "random seed of the initial configuration", lo=1, hi=2**31 - 1)
    t_thermo: float = _f(1.0, "interval of the progress lines (simulated time, steps/s, ETA)",
                         lo=0.0, lo_open=True, unit="(d/g)^1/2")
    engine: str = _f("lammps", "the engine the deck is written for: 'lammps' (its Python module, in-process) or "
                               "'liggghts' (LIGGGHTS 3.8, the liggghts executable, granflow_wf/templates/dialects/"
                               "liggghts.j2)",
                     choices=DECK_ENGINES)

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        name = cls.__dict__.get("geometry")
        if name:
            if name in REGISTRY and REGISTRY[name].__qualname__ != cls.__qualname__:
                raise TypeError(f"two geometries are named {name!r}: {REGISTRY[name].__module__} and {cls.__module__}")
            REGISTRY[name] = cls

    # ---- what a geometry declares -------------------------------------------------------
    @classmethod
    def folder(cls) -> str:
        """The geometry's folder in ``granflow_wf/geometries``: the package its class lives in."""
        return cls.__module__.split(".")[-2]

    @classmethod
    def template(cls) -> str:
        """The template that renders the deck: ``deck.lmp.j2`` in the geometry's folder (it may
        extend the shared templates of ``granflow_wf/templates``)."""
        return f"{cls.folder()}/deck.lmp.j2"

    def configuration(self):
        """The initial configuration (``build.Configuration``) that the data file holds."""
        raise NotImplementedError(f"{type(self).__name__} declares no initial configuration")

    def species(self) -> dict[int, dict]:
        """Diameter, mass, name and motion of each atom type: "free", "fixed", "wall" (moves as one
        body), "moved" (a wall grain that a fix moves on a prescribed path, such as fix move: not
        integrated, touching the grains), or "stage" (touches nothing: the stick-slip spring's far
        end)."""
        raise NotImplementedError(f"{type(self).__name__} declares no species")

    def context(self) -> dict[str, Any]:
        """Numbers the geometry's template needs beyond the fields and ``derived()``."""
        return {}

    def precision_targets(self) -> dict[str, float]:
        """The stopping rule's targets (``granflow_wf.stopping``): the standard error wanted of
        each named column of the time series; none, and the run goes for its whole time."""
        return {}

    def steady_series(self) -> dict[str, float | None]:
        """The series columns whose transients the stopping rule waits out, each with the most
        that it may drift over the steady state (None: no bound, but that no drift is seen); a
        geometry with ``precision_targets`` names them."""
        return {}

    def total_steps(self) -> int:
        """The step at which the deck ends (with a stopping rule: the latest step it may end at)."""
        d = self.derived()
        return d.get("settle_steps", 0) + d.get("shear_steps", d.get("run_steps", 0))

    @classmethod
    def analysis(cls):
        """The geometry's analysis: the module ``analysis`` of its folder, whose ``analyze(run)``
        reduces a finished run (a ``rundir.RunDir``), writes ``OUTPUTS`` and returns its numbers,
        and whose ``headline(result)`` is the line ``granflow analyze`` prints. Imported by name,
        and only when a run is analysed: the analyses load MDAnalysis, scipy and pandas, which
        rendering and running never need (about a second of every job's start)."""
        if not cls.OUTPUTS:
            raise ParamError(f"the {cls.geometry} geometry declares no analysis")
        return importlib.import_module(f"{cls.__module__.rsplit('.', 1)[0]}.analysis")

    # ---- construction -------------------------------------------------------------------
    def __post_init__(self):
        for f in dataclasses.fields(self):
            self._check(f, getattr(self, f.name))
        if self.engine == "liggghts" and self.tangential != "eq1":
            raise ParamError(f"tangential = {self.tangential!r} is not allowed with engine = 'liggghts': the LIGGGHTS "
                             "dialect writes Eq. (1) only (tangential = 'eq1'); LIGGGHTS' own tangential history "
                             "model is not LAMMPS's gran/hooke/history")
        if not self.dt <= (limit := model.max_time_step(self.gamma_n, self.k_n)):
            raise ParamError(
                f"dt = {self.dt:g} does not resolve a collision of k_n = {self.k_n:g}, e = {self.e:g}: t_col = "
                f"{self.t_col:.4g}, and dt must be ≤ t_col/{model.MIN_STEPS_PER_COLLISION} = {limit:.4g}"
            )
        for f in dataclasses.fields(self):
            if f.metadata["unit"] == TIME and f.name != "dt" and not getattr(self, f.name) / self.dt <= MAX_STEPS:
                raise ParamError(f"{f.name} = {getattr(self, f.name)!r} is not allowed: at dt = {self.dt:g} it would "
                                 "take "
                                 f"{getattr(self, f.name) / self.dt:.3g} steps; {f.name} must be ≤ "
                                 f"{MAX_STEPS * self.dt:.4g} (d/g)^1/2, {MAX_STEPS:,} steps")

    def check_derived(self) -> dict[str, Any]:
        """``derived()``, refused when a value overflows (a field far too large for its fellows),
        or a count of steps is more than LAMMPS counts (``MAX_STEPS``)."""
        out = self.derived()
        for k, v in out.items():
            if k.endswith("_steps") and isinstance(v, int) and v > MAX_STEPS:
                # a count of steps is named after the duration it comes from: settle_steps, t_settle
                key = f"t_{k[:-len('_steps')]}"
                key = key if key in self.keys() else k
                raise ParamError(f"{key} = {getattr(self, key, v)!r} is not allowed: at dt = {self.dt:g} it makes "
                                 f"{k} = {v:,}, more steps than LAMMPS counts in a run ({MAX_STEPS:,}); shorten "
                                 f"{key}")
        bad = [k for k, v in out.items() if isinstance(v, float) and not math.isfinite(v)]
        if bad:
            huge = [f.name for f in dataclasses.fields(self) if isinstance(getattr(self, f.name), (int, float))
                    and not isinstance(getattr(self, f.name), bool) and abs(getattr(self, f.name)) > 1e100]
            raise ParamError(f"{', '.join(huge) or 'the parameters'}: the derived {', '.join(bad)} overflow "
                             f"({', '.join(f'{k} = {out[k]}' for k in bad)}); choose smaller values")
        return out

    @classmethod
    def _check(cls, f, value):
        meta = f.metadata
        if meta["choices"] is not None:
            if value not in meta["choices"]:
                raise ParamError(f"{f.name} = {value!r} is not allowed: {f.name} must be {_allowed(meta)}")
            return
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ParamError(f"{f.name} = {value!r} is not a finite number: {f.name} must be {_allowed(meta)}")
        if isinstance(f.default, float) and abs(value) > MAX_MAGNITUDE:
            # no cell needs such a number, and its products overflow in the deck (U = 1e308: LAMMPS
            # "Non-numeric variable value", the key unnamed)
            raise ParamError(f"{f.name} = {value!r} is not allowed: it is far beyond any cell; {f.name} must be "
                             f"{_allowed(meta)}, and at most {MAX_MAGNITUDE:g} in size")
        lo, hi = meta["lo"], meta["hi"]
        bad = (lo is not None and (value < lo or (meta["lo_open"] and value == lo))) or (
            hi is not None and (value > hi or (meta["hi_open"] and value == hi))
        )
        if bad:
            unit = f" ({meta['unit']})" if meta["unit"] else ""
            raise ParamError(f"{f.name} = {value!r} is not allowed: {f.name}{unit} must be {_allowed(meta)}")

    @classmethod
    def keys(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def parse(cls, settings: dict[str, Any]) -> Params:
        """Build from text or YAML values, refusing unknown keys and malformed values."""
        fields = {f.name: f for f in dataclasses.fields(cls)}
        kwargs = {}
        for key, raw in settings.items():
            if key not in fields:
                near = difflib.get_close_matches(str(key), fields, n=1)
                hint = f" Did you mean {near[0]!r}?" if near else ""
                raise ParamError(
                    f"unknown key {key!r} for geometry {cls.geometry!r}.{hint} "
                    f"Allowed keys: {', '.join(fields)}"
                )
            kwargs[key] = _convert(fields[key], raw)
        try:
            p = cls(**kwargs)
        except TypeError as err:  # a field without default left out
            raise ParamError(f"{cls.geometry}: {err}") from None
        p.check_derived()
        return p

    def replace(self, **changes) -> Params:
        return dataclasses.replace(self, **changes)

    def settings(self) -> dict[str, str]:
        """The fields that differ from their defaults, as text that ``parse`` reads back as this
        very set: what ``granflow render --set KEY=VALUE`` takes."""
        out = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value != f.default:
                out[f.name] = repr(float(value)) if isinstance(value, float) else str(value)
        return out

    # ---- derived quantities -------------------------------------------------------------
    @property
    def gamma_n(self) -> float:
        return model.gamma_n(self.e, self.k_n)

    @property
    def gamma_s(self) -> float:
        return model.gamma_s(self.gamma_n)

    @property
    def t_col(self) -> float:
        return model.t_col(self.gamma_n, self.k_n)

    def steps(self, duration: float) -> int:
        """A duration in (d/g)^1/2 as a whole number of time steps (at least one)."""
        return max(1, round(duration / self.dt))

    def derived(self) -> dict[str, Any]:
        """Values computed from the fields, written to params.json beside them."""
        c = model.contact(self.e, self.k_n, self.mu, model.M, self.dt)
        c.pop("e"), c.pop("k_n"), c.pop("mu"), c.pop("dt")
        c["k_t"] = self.k_t_over_k_n * self.k_n if self.tangential == "history" else 0.0
        c["thermo_steps"] = self.steps(self.t_thermo)
        return c

    def name(self, extra: tuple[str, ...] = ()) -> str:
        """A run directory name built from the parameters, e.g. e0.92_P24_U33.5; ``extra``
        adds keys that a sweep varies beyond the geometry's usual ones."""
        return _label(self, list(self.name_keys) + [k for k in extra if k not in self.name_keys])

    def unique_name(self) -> str:
        """``name()``, plus a short hash of the fields that differ from their defaults beyond the
        name's own keys, so that two parameter sets never share a default run directory."""
        defaults = type(self)()
        other = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                 if f.name not in self.name_keys and getattr(self, f.name) != getattr(defaults, f.name)}
        if not other:
            return self.name()
        return f"{self.name()}_{hashlib.sha256(json.dumps(other, sort_keys=True).encode()).hexdigest()[:8]}"

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def identity(self) -> dict[str, Any]:
        """The fields that make a packing what it is: every field, unless a geometry leaves out
        ones that change nothing."""
        return self.as_dict()

    def packing(self) -> Params:
        """The settle-only run whose final state this run starts from: the same fields, with
        the drive switched off."""
        return self.replace(**self.PROTOCOL)

    def packing_name(self) -> str:
        """A readable name, plus a hash of every field, so that two packings never share one."""
        p = self.packing()
        digest = hashlib.sha256(json.dumps(p.identity(), sort_keys=True).encode()).hexdigest()[:8]
        return f"{_label(p, [k for k in self.name_keys if k not in self.PROTOCOL] + list(self.packing_keys))}_{digest}"


#: how a run's name abbreviates a key
SHORT_KEYS = {"P_ext": "P", "theta": "th", "U_sp": "Usp"}


def _label(p: Params, keys: list[str]) -> str:
    """``e0.92_P24_U33.5``: each key, abbreviated, with its value."""
    return "_".join(f"{SHORT_KEYS.get(k, k)}{_fmt(getattr(p, k))}" for k in keys)


def _fmt(value) -> str:
    """The value as a name shows it: short (%g) where that reads back as the same number, else
    in full, so that two values never share a name."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        short = f"{value:g}"
        return short if float(short) == value else repr(float(value))
    return str(value)


def _convert(f, raw):
    """Text from the command line or a YAML scalar to the field's type."""
    typ = f.type if isinstance(f.type, type) else {"float": float, "int": int, "str": str, "bool": bool}[f.type]
    if typ is str:
        if not isinstance(raw, str) or not _TOKEN.fullmatch(raw):
            raise ParamError(f"{f.name} = {raw!r} is not allowed: {f.name} must be {_allowed(f.metadata)}")
        return raw
    if isinstance(raw, bool):
        raise ParamError(f"{f.name} = {raw!r} is not a number: {f.name} must be {_allowed(f.metadata)}")
    try:
        if isinstance(raw, str) and not _NUMBER.fullmatch(raw):
            raise ValueError
        if typ is int:
            value = float(raw)
            if not value.is_integer():
                raise ValueError
            return int(value)
        return float(raw)
    except (TypeError, ValueError):
        kind = "an integer in decimal digits (such as 150)" if typ is int else \
            "a number in decimal digits (such as 0.5 or 2e-4)"
        raise ParamError(f"{f.name} = {raw!r} is not {kind}: {f.name} must be {_allowed(f.metadata)}") from None


def _row_count(L: float, d_w: float, gap: float) -> int:
    """Grains in a wall row of length L: as many of diameter d_w as fit at the gap."""
    return max(1, round(L / (d_w + gap)))


@dataclass(frozen=True)
class Grains(Params):
    """What every geometry of settling grains shares, whatever holds them: N grains of one size or
    several, settled for t_settle, with time series, dumps and restart files. A geometry on this
    base builds its own container (a ring of wall grains, say) in ``configuration()``; the planar
    slab is ``Walls``."""

    # the builder holds every grain in memory; ten million is far beyond a 2D study on a cluster
    N: int = _f(750, "number of grains", lo=1, hi=10**7)
    # beyond the paper: grains of unequal size, whose mass scales with their area, with Eq. (1)
    # generalised so that every pair keeps e (model.contact_mass)
    polydispersity: float = _f(0.0, "half-width delta of the grains' diameters, which lie in [1 - delta, 1 + delta] "
                                    "d (0: monodisperse, the paper's)", lo=0.0, hi=0.5, unit="d")
    size_distribution: str = _f("uniform", "how the diameters are drawn (seeded): uniform over size_classes evenly "
                                           "spaced diameters, or bidisperse (1 - delta and 1 + delta, a fraction "
                                           "small_fraction of small ones)", choices=("uniform", "bidisperse"))
    size_classes: int = _f(5, "diameters of a uniform size distribution (each an atom type: LAMMPS damps by type "
                              "pair)", lo=2, hi=20)
    small_fraction: float = _f(0.5, "the fraction of small grains in a bidisperse mixture", lo=0.0, hi=1.0,
                               lo_open=True, hi_open=True)
    t_settle: float = _f(20.0, "settling time under vertical gravity (and the load, if any) before the drive",
                         lo=0.0, unit="(d/g)^1/2")
    t_sample: float = _f(0.1, "averaging window of each line of the time series", lo=0.0, lo_open=True,
                         unit="(d/g)^1/2")
    t_dump: float = _f(1.0, "interval between dumps of the grains", lo=0.0, lo_open=True, unit="(d/g)^1/2")
    t_restart: float = _f(20.0, "interval between restart files", lo=0.0, lo_open=True, unit="(d/g)^1/2")
    series_stride: int = _f(10, "the time series averages every this many steps of its window (1: every step; "
                                "the window is rounded to a whole number of strides)", lo=1, hi=1000)

    RESTARTABLE: ClassVar[bool] = True
    #: the fields of the size distribution, which change nothing at polydispersity = 0
    SIZE_KEYS: ClassVar[tuple[str, ...]] = ("polydispersity", "size_distribution", "size_classes", "small_fraction")

    def identity(self) -> dict[str, Any]:
        # a monodisperse packing's name does not depend on how sizes would have been drawn
        out = super().identity()
        if self.polydispersity == 0.0:
            for k in self.SIZE_KEYS:
                out.pop(k)
        return out

    @property
    def grain_sizes(self) -> tuple[float, ...]:
        """The grains' diameters, one a size class: (d,) when monodisperse."""
        lo, hi = model.D - self.polydispersity, model.D + self.polydispersity
        if self.polydispersity == 0.0:
            return (model.D,)
        if self.size_distribution == "bidisperse":
            return (lo, hi)
        n = self.size_classes
        return tuple(lo + (hi - lo) * k / (n - 1) for k in range(n))

    @property
    def size_weights(self) -> tuple[float, ...]:
        """The probability of each size class."""
        if self.size_distribution == "bidisperse" and self.polydispersity > 0:
            return (self.small_fraction, 1.0 - self.small_fraction)
        return (1.0 / len(self.grain_sizes),) * len(self.grain_sizes)

    def size_class(self) -> np.ndarray:
        """Each grain's size class (an index into ``grain_sizes``), drawn from a seeded stream of
        its own, so that the monodisperse start is the same whatever else the configuration draws."""
        sizes = self.grain_sizes
        if len(sizes) == 1:
            return np.zeros(self.N, int)
        return np.random.default_rng([self.seed, 2]).choice(len(sizes), self.N, p=self.size_weights)

    def __post_init__(self):
        super().__post_init__()
        window = self.sample_steps * self.dt
        if abs(window - self.t_sample) > WINDOW_TOLERANCE * self.t_sample:
            # the worst rounding, half a stride and half a step, is within the tolerance from here on
            smallest = (self.series_stride + 1) / 2 * self.dt / WINDOW_TOLERANCE
            raise ParamError(f"t_sample = {self.t_sample!r} is not allowed: the series averages whole windows of "
                             f"series_stride = {self.series_stride} steps of dt = {self.dt:g}, and this one comes to "
                             f"{self.sample_steps} steps, {window:.4g} (d/g)^1/2, more than "
                             f"{WINDOW_TOLERANCE:.0%} from it (the settling and the restarts are counted in windows); "
                             f"t_sample must be ≥ {smallest:.4g} (d/g)^1/2, or a whole multiple of series_stride·dt = "
                             f"{self.series_stride * self.dt:.4g}, or take a smaller series_stride")

    @property
    def sample_steps(self) -> int:
        """Steps in a window of the series: a whole number of strides (LAMMPS's ave/time
        needs it). Evaluating the series' variables at every step left the Couette deck at 0.82
        of the bare one and the chute's at 0.37 (its per-atom variables); the default stride of
        10 brings them to 0.93 and 0.79 (measured: benchmarks/run.py). Ten steps still sample a
        collision (44 steps) four times."""
        stride = self.series_stride
        return stride * max(1, round(self.steps(self.t_sample) / stride))

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        out.update(
            # whole windows of the series, so that a run started from a shared settled
            # packing continues the packing's series without a broken window
            settle_steps=self.sample_steps * round(self.t_settle / self.t_sample),
            sample_steps=self.sample_steps,
            dump_steps=self.steps(self.t_dump),
            # whole windows of the time series between restarts, so that a resumed run
            # continues the series without a broken window
            restart_steps=self.sample_steps * max(1, round(self.t_restart / self.t_sample)),
        )
        return out


@dataclass(frozen=True)
class Walls(Grains):
    """The planar slab: the grains resting on a rigid row of wall grains of diameter d_w,
    periodic along x with length L."""

    L: float = _f(30.0, "cell length along x (periodic)", lo=1.0, unit="d")
    d_w: float = _f(2.0, "diameter of the wall grains", choices=(1.0, 2.0))
    wall_gap: float = _f(-1.0, "gap between neighbouring wall grains; -1 chooses the measured default "
                               "(0.5 d for d_w = 2, touching for d_w = 1)", lo=-1.0, unit="d")
    wall_jitter: float = _f(0.0, "each wall grain shifted along x by a seeded uniform draw in ±wall_jitter (a "
                                 "disordered wall; at most half the gap, so that wall grains never overlap)",
                            lo=0.0, unit="d")
    wall_offset: float = _f(0.0, "each wall grain shifted along y by a seeded uniform draw in ±wall_offset (a "
                                 "bumpy wall)", lo=0.0, hi=0.5, unit="d")
    preparation: str = _f("lattice", "how the grains start: 'lattice', the triangular array of monodisperse disks "
                                     "(the same for every seed but for the velocities), or 'random', deposited at a "
                                     "seeded random over twice the packed height (each seed its own packing), which "
                                     "the settling compacts", choices=("lattice", "random"))

    #: measured: a crystal slid over touching d_w = 2 wall grains but not over ones with gaps of
    #: 0.5 d (at U = 5, P_ext = 24); touching d_w = 1 walls hold
    DEFAULT_WALL_GAP: ClassVar[dict[float, float]] = {2.0: 0.5, 1.0: 0.0}

    def __post_init__(self):
        super().__post_init__()
        if self.wall_gap != -1.0 and self.wall_gap < 0:
            raise ParamError(f"wall_gap = {self.wall_gap!r} is not allowed: wall_gap must be ≥ 0, or -1 for the "
                             "default")
        per_row = math.floor(self.L / max(self.grain_sizes))
        if self.N < per_row:
            raise ParamError(f"N = {self.N} is too small for a cell of L = {self.L:g}: N must be ≥ {per_row} "
                             f"(one full layer)")
        self._check_row("d_w, wall_gap", self.d_w, self.wall_gap, self.n_wall, self.wall_spacing)

    def _check_row(self, keys: str, d_w: float, wall_gap: float, n: int, spacing: float) -> None:
        """Refuse a wall row (its keys named in ``keys``) that a grain could fall through."""
        if n < 2:
            raise ParamError(f"L = {self.L:g} holds fewer than two wall grains of {keys.split(',')[0]} = {d_w:g}")
        actual = spacing - d_w
        if not 0.0 <= actual < model.D:
            raise ParamError(f"L = {self.L:g}, {keys} = {d_w:g}, {wall_gap:g}: evenly spaced wall "
                             f"grains would leave gaps of {actual:.3g} d; the gap must be ≥ 0 and < {model.D:g} d "
                             "or grains fall through the wall")
        if self.wall_jitter > actual / 2 + 1e-12:
            raise ParamError(f"wall_jitter = {self.wall_jitter:g} is not allowed here: at most half the gap between "
                             f"wall grains ({actual:.3g} d / 2), or neighbouring wall grains could overlap")
        # the widest opening two neighbours can leave: pushed apart along x and y at once
        widest = math.hypot(spacing + 2 * self.wall_jitter, 2 * self.wall_offset) - d_w
        if widest >= model.D:
            raise ParamError(f"wall_jitter = {self.wall_jitter:g}, wall_offset = {self.wall_offset:g}: two "
                             "neighbouring "
                             f"wall grains could open a gap of {widest:.3g} d, and a grain of {model.D:g} d falls "
                             "through it; make them smaller")

    def identity(self) -> dict[str, Any]:
        # the lattice was the only preparation before the random one: its packings keep their names
        out = super().identity()
        if self.preparation == "lattice":
            out.pop("preparation")
        return out

    @property
    def gap(self) -> float:
        return self.DEFAULT_WALL_GAP[self.d_w] if self.wall_gap == -1.0 else self.wall_gap

    @staticmethod
    def _row_words(d_w: float, gap: float) -> str:
        return f"d_w = {d_w:g}, " + ("touching" if gap == 0 else f"gaps {gap:g} d")

    def set_up(self) -> str:
        """The walls (and, in a sheared cell, its protocol) in words, for every row and figure
        that rests on the run: whether it is the paper's own set-up, and if not, what it is."""
        return f"wall {self._row_words(self.d_w, self.gap)}" + (" (the paper's d_w/d)" if self.d_w == 2 else
                                                                  " (the paper's is d_w/d = 2)")

    @property
    def n_wall(self) -> int:
        """Wall grains per wall: as many as fit at the requested gap, spaced evenly over L."""
        return _row_count(self.L, self.d_w, self.gap)

    def row(self, which: int) -> tuple[float, int, float, int]:
        """One wall's design (``which``: 0 the bottom, 1 the top): the diameter of its grains,
        how many there are in its row, their spacing, and its layers of grains."""
        return self.d_w, self.n_wall, self.wall_spacing, 1

    @property
    def wall_spacing(self) -> float:
        return self.L / self.n_wall

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        out.update(wall_gap=self.wall_spacing - self.d_w, n_wall=self.n_wall, wall_spacing=self.wall_spacing)
        return out


@dataclass(frozen=True)
class Cell(Walls):
    """The sheared cells: the grains between the bottom wall and a top wall (mass M_w) that is
    free in y under the load P_ext per unit length plus its own weight. The packing settles
    under the load for t_settle with the top wall at rest, then is sheared for t_shear; how the
    top wall is driven along x is what tells the geometries apart."""

    M_w: float = _f(30.0, "mass of the top wall", lo=0.0, lo_open=True, unit="m")
    P_ext: float = _f(24.0, "load per unit length on the top wall", lo=0.0, lo_open=True, unit="mg/d")
    t_shear: float = _f(100.0, "shearing time", lo=0.0, unit="(d/g)^1/2")
    U_pre: float = _f(0.0, "velocity of the drive (the top wall, or the stick-slip stage) during the pre-shear, "
                           "before it slows to its own", lo=0.0, unit="(gd)^1/2")
    t_pre: float = _f(0.0, "duration of the pre-shear at U_pre, at the start of t_shear (0: none)", lo=0.0,
                      unit="(d/g)^1/2")
    # the top wall may differ from the bottom one: the bottom must hold a static crystal, the
    # top must grip grains that shear
    top_d_w: float = _f(-1.0, "diameter of the top wall's grains (-1: d_w)", choices=(-1.0, 1.0, 2.0))
    top_wall_gap: float = _f(-1.0, "gap between neighbouring top-wall grains (-1: wall_gap if top_d_w is d_w, "
                                   "else the measured default for top_d_w)", lo=-1.0, unit="d")
    top_layers: int = _f(1, "layers of grains in the top wall: 2 glues a unit grain into every pocket of its "
                            "row, on the grains' side", lo=1, hi=2)

    #: the wall time series: stresses on both walls, h, the top wall's displacement and velocity,
    #: the grains' mean x velocity
    SERIES: ClassVar[tuple[str, ...]] = ("wall.dat",)

    @property
    def top_diameter(self) -> float:
        return self.d_w if self.top_d_w == -1.0 else self.top_d_w

    @property
    def top_gap(self) -> float:
        if self.top_wall_gap != -1.0:
            return self.top_wall_gap
        return self.gap if self.top_diameter == self.d_w else self.DEFAULT_WALL_GAP[self.top_diameter]

    def row(self, which: int) -> tuple[float, int, float, int]:
        if which == 0:
            return super().row(0)
        n = _row_count(self.L, self.top_diameter, self.top_gap)
        return self.top_diameter, n, self.L / n, self.top_layers

    def set_up(self) -> str:
        # the paper's cells: d_w/d = 2 on both walls, sheared from the settled packing
        paper_cell = self.d_w == 2 and self.top_diameter == 2 and self.top_layers == 1 and self.t_pre == 0
        if paper_cell:
            return f"the paper's cell: both walls {self._row_words(2, self.gap)}, no pre-shear"
        top = self._row_words(self.top_diameter, self.top_gap)
        top += ", a glued second layer" if self.top_layers > 1 else ""
        pre = f"pre-sheared at U = {self.U_pre:g} for {self.t_pre:g}" if self.t_pre > 0 else "no pre-shear"
        return f"not the paper's cell: bottom wall {self._row_words(self.d_w, self.gap)}, top wall {top}, {pre}"

    @property
    def n_top(self) -> int:
        """Grains in the top wall: its row, and one glued grain per pocket of a second layer."""
        _, n, _, layers = self.row(1)
        return n * layers

    @property
    def m_wall_grain(self) -> float:
        """Each top-wall grain carries an equal share of M_w, so the wall accelerates as one body."""
        return self.M_w / self.n_top

    def __post_init__(self):
        super().__post_init__()
        if self.t_pre >= self.t_shear and self.t_shear > 0:
            raise ParamError(f"t_pre = {self.t_pre:g} is not allowed: the pre-shear must end before the drive "
                             f"does, t_pre < t_shear = {self.t_shear:g}")
        if self.top_wall_gap != -1.0 and self.top_wall_gap < 0:
            raise ParamError(f"top_wall_gap = {self.top_wall_gap!r} is not allowed: top_wall_gap must be ≥ 0, or -1 "
                             "for the default")
        d_w, n, spacing, _ = self.row(1)
        self._check_row("top_d_w, top_wall_gap", d_w, self.top_gap, n, spacing)
        if not self.m_wall_grain > 0:
            raise ParamError(f"M_w = {self.M_w!r} is not allowed: shared over {self.n_top} wall grains it leaves each "
                             "a mass of 0; M_w must be a positive number that a grain's mass can hold")

    def configuration(self):
        return build.cell(self, top=True)

    def species(self) -> dict[int, dict]:
        # a fixed wall grain never moves, so its mass only enters LAMMPS's m_eff (compensated)
        return build.species(("bottom wall", self.d_w, model.M),
                             ("top wall", self.top_diameter, self.m_wall_grain, "wall"),
                             grain=self.grain_sizes)

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        _, n, spacing, _ = self.row(1)
        out.update(
            top_wall_gap=spacing - self.top_diameter,
            n_top=self.n_top,
            m_wall_grain=self.m_wall_grain,
            load_per_wall_grain=self.P_ext * self.L / self.n_top,
            pre_steps=out["settle_steps"] + (self.steps(self.t_pre) if self.t_pre > 0 else 0),
            shear_steps=self.steps(self.t_shear) if self.t_shear > 0 else 0,
        )
        return out


def parse_sets(pairs: list[str]) -> dict[str, str]:
    """``["U=10", "e=0.92"]`` to a dict, refusing anything that is not KEY=VALUE."""
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise ParamError(f"--set {pair!r} is not KEY=VALUE: --set takes KEY=VALUE, e.g. --set N=150")
        out[key.strip()] = value.strip()
    return out

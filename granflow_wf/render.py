"""The Jinja environment, and template -> run directory.

Only typed numbers and tokens from fixed sets can reach a deck: the environment's ``finalize``
refuses anything else (``granflow_wf.tokens``), so no config or command-line string is ever
pasted into LAMMPS input (which has a ``shell`` command and expands ``${...}`` and ``$(...)``).

The templates are package data: the shared ones (``base.lmp.j2``, the sheared cells'
``cell.lmp.j2`` and the engines' dialects) in ``granflow_wf/templates``, and each geometry's
``deck.lmp.j2`` in its folder, by the name ``GEOMETRY_FOLDER/deck.lmp.j2``.
"""
from __future__ import annotations

import json
import math
import platform
import re
import subprocess
from importlib import metadata
from pathlib import Path

import jinja2
import numpy as np

from . import __version__, atomic, model, rundir
from .params import Params
from .tokens import RenderError, Token, Trusted

PACKAGE = Path(__file__).resolve().parent
#: the shared templates, and the folder of the geometries' own (each ``NAME/deck.lmp.j2``)
TEMPLATES = PACKAGE / "templates"
GEOMETRY_TEMPLATES = PACKAGE / "geometries"


#: a prime that scrambles the spacing of dumps (see couette.lmp.j2); the reference engine uses
#: the same rule through :func:`next_dump`
DUMP_STRIDE = 7919


def next_dump(step: int, every: int) -> int:
    """The step of the next dump after ``step``: one in each interval of ``every`` steps, at an
    offset that scrambles with the interval (k^2 times a prime, modulo ``every``), so never in
    step with a periodic drive. A fixed
    function of the step, so a resumed run dumps where an uninterrupted one does."""
    def at(k):  # the dump of interval k: a quadratic residue, so the gaps do not repeat
        return k * every + (k * k * DUMP_STRIDE) % every

    k = step // every
    return at(k) if at(k) > step else at(k + 1)


#: the grain dump's per-atom columns (RunDir.universe maps the extra ones)
DUMP_COLUMNS = Token("id type x y z vx vy vz " + " ".join(rundir.EXTRA_COLUMNS))


def _finalize(value):
    if isinstance(value, jinja2.Undefined):
        str(value)  # StrictUndefined raises here, naming the missing value
    if isinstance(value, (Token, Trusted)):
        return value
    if isinstance(value, (bool, np.bool_)):
        return "1" if value else "0"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            raise RenderError(f"refusing to write the non-finite number {value!r} into a deck")
        return repr(float(value))
    raise RenderError(f"refusing to write {value!r} ({type(value).__name__}) into a deck: "
                      "only numbers and fixed tokens are allowed")


def environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader([TEMPLATES, GEOMETRY_TEMPLATES]),
        undefined=jinja2.StrictUndefined,
        finalize=_finalize,
        autoescape=False,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )


def lammps_meff(m_i: float, m_j: float) -> float:
    """The effective mass with which LAMMPS's gran/hooke damps a contact of masses m_i, m_j: the
    reduced mass of two grains, also when one is a wall grain that never moves."""
    return model.pair_reduced_mass(m_i, m_j)


def _touches(sa: dict, sb: dict) -> bool:
    """Whether two species meet: a grain and anything but the stage (wall grains belong to
    rigid walls, and the stage touches nothing)."""
    motions = (sa["motion"], sb["motion"])
    return "free" in motions and "stage" not in motions


def _contact_mass(sa: dict, sb: dict) -> float:
    """Eq. (1)'s damping mass for a pair of species: of two grains, or of a grain and a wall."""
    grains = [s["m"] for s in (sa, sb) if s["motion"] == "free"]
    return float(model.contact_mass(*grains))


def pair_table(p: Params, species: dict[int, dict]) -> dict:
    """Eq. (1) for every pair of atom types, as LAMMPS gran/hooke sub-styles.

    Eq. (1) damps every contact with m/2 (``model.contact_mass`` for grains of unequal mass).
    LAMMPS damps with m_i m_j/(m_i + m_j), which is m/2 only between two grains of mass m: a
    pair with a wall grain (which LAMMPS integrates or not, but whose mass it uses) or with a
    grain of another mass gets its damping constants scaled by contact_mass / m_eff. Pairs of
    wall grains never interact (they belong to rigid walls) and are excluded from the neighbour lists, as is
    every pair with the stick-slip stage.
    """
    style = "gran/hooke" if p.tangential == "eq1" else "gran/hooke/history"
    k_t = p.k_t_over_k_n * p.k_n if p.tangential == "history" else 0.0  # eq1: no tangential spring
    subs, coeffs, excluded = [], [], []
    types = sorted(species)
    for a in types:
        for b in types:
            if b < a:
                continue
            sa, sb = species[a], species[b]
            if not _touches(sa, sb):
                excluded.append((a, b))
                why = "the stage touches nothing" if "stage" in (sa["motion"], sb["motion"]) else "rigid walls"
                coeffs.append(dict(i=a, j=b, sub=Token("none"), why=Token(f"{sa['name']} - {sb['name']}: {why}")))
                continue
            scale = _contact_mass(sa, sb) / lammps_meff(sa["m"], sb["m"])
            coef = (p.k_n, k_t, p.gamma_n * scale, p.gamma_s * scale, p.mu)
            if coef not in subs:
                subs.append(coef)
            coeffs.append(dict(i=a, j=b, index=subs.index(coef) + 1, scale=scale,
                               why=Token(f"{sa['name']} - {sb['name']}")))
    hybrid = len(subs) > 1
    if not hybrid:  # one set of coefficients for all; wall-wall pairs are excluded anyway
        coeffs = [dict(i=Token("*"), j=Token("*"), sub=Token(""), why=Token("every pair of types"))]
    for c in coeffs:
        if "index" in c:
            c["sub"] = Token(f"{style} {c['index']}")
    return dict(style=Token(style), hybrid=hybrid, excluded=excluded, coeffs=coeffs,
                subs=[dict(k_n=s[0], k_t=s[1], gamma_n=s[2], gamma_t=s[3], mu=s[4]) for s in subs])


def absolute_damping_table(p: Params, species: dict[int, dict]) -> dict:
    """Eq. (1) for LIGGGHTS: one matrix a property over every pair of atom types. With
    ``absolute_damping on`` the damping force is gamma_abs v_n with no mass factor, so
    gamma_abs = gamma_n m/2 (``model.contact_mass`` for unequal grains) is Eq. (1) for every
    pair, walls included: no pair needs the rescaling that LAMMPS's m_eff asks for (measured in
    docs/liggghts-notes.md). Params allows only tangential = eq1 with LIGGGHTS."""
    types = sorted(species)
    n = len(types)
    # row by row over the types; a pair that never touches (walls, the stage) keeps m/2
    mass = [_contact_mass(species[a], species[b]) if _touches(species[a], species[b]) else model.reduced_mass()
            for a in types for b in types]
    values = dict(kn=[p.k_n] * n * n, kt=[0.0] * n * n, gamman_abs=[p.gamma_n * m for m in mass],
                  gammat_abs=[p.gamma_s * m for m in mass], coefficientFriction=[p.mu] * n * n)
    return dict(n_types=n, properties=[dict(name=Token(k), matrix=v) for k, v in values.items()])


class Dialect:
    """The engine's macros (granflow_wf/templates/dialects/ENGINE.j2), as the templates call them. A string
    argument must be a :class:`Token`; what a macro returns is :class:`Trusted` deck text."""

    def __init__(self, module):
        self._module = module

    def __getattr__(self, name):
        macro = getattr(self._module, name)

        def call(*args):
            return Trusted(macro(*(a if isinstance(a, Trusted) or not isinstance(a, str) else Token(a)
                                   for a in args)))
        return call


def git_revision() -> str:
    """The project's git revision, with "+dirty" when the tree has changes; "unknown" outside git
    (a package installed from a wheel, whose site-packages may well lie inside another checkout)."""
    root = PACKAGE.parent
    if not (root / "pyproject.toml").exists():
        return "unknown"
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return rev.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def versions() -> dict[str, str]:
    out = {"granflow_wf": __version__, "git": git_revision(), "python": platform.python_version()}
    for pkg in ("lammps", "numpy", "jinja2", "MDAnalysis", "snakemake"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def _refuse_overlaps(p: Params, config, species: dict[int, dict]) -> None:
    """Refuse an initial configuration in which two disks overlap: Eq. (1)'s stiff spring would
    throw them apart at the first step (measured: a hand-made lattice blew up at run time)."""
    untouchable = {t for t, s in species.items() if s["motion"] == "stage"}
    found = config.overlaps(touching=untouchable)
    if found:
        i, j, depth = found[0]
        name = {t: s["name"] for t, s in species.items()}
        where = ", ".join(f"atom {k + 1} ({name.get(int(config.type[k]), 'type ' + str(config.type[k]))}, d = "
                          f"{config.diameter[k]:g}, at {config.x[k, 0]:.4g}, {config.x[k, 1]:.4g})" for k in (i, j))
        raise RenderError(f"{p.geometry}: the initial configuration has {len(found)} overlapping pair(s); the worst, "
                          f"by {depth:.3g} d: {where}. Change the parameters that place them (granflow keys "
                          f"{p.geometry})")


def render(p: Params, out: Path, overwrite: bool = False) -> Path:
    """Write the deck (and, for a geometry that writes restarts, its resume deck), the data file
    and params.json for ``p`` into ``out``, under the run directory's lock (a run that holds it
    is refused: it would go on under the old deck and leave its outputs under the new one). A
    directory that holds a finished run is refused unless ``overwrite``, which first clears
    every output of the old run. Every file is written to a temporary name and renamed, so a
    link planted under its name is replaced, never followed. params.json, written last, records
    the sha256 of the other three and of itself, which ``run`` and ``analyze`` check."""
    out = Path(out)
    p.check_derived()
    out.mkdir(parents=True, exist_ok=True)
    run = rundir.RunDir(out)
    with run.locked():
        _render(p, run, overwrite)
    return out


def _render(p: Params, run: rundir.RunDir, overwrite: bool) -> None:
    out = run.dir
    if run.is_done() and not overwrite:
        raise RenderError(f"{out} holds a finished run ({rundir.DONE}): its results would no longer match its "
                          "parameters; render with --overwrite to replace it and clear its outputs")
    config = p.configuration()
    species = p.species()
    _refuse_overlaps(p, config, species)
    derived = p.derived()
    context = dict(
        p=p,
        d=derived,
        name=Token(p.name()),
        geometry=Token(p.geometry),
        version=Token(__version__),
        species=species,
        pair=pair_table(p, species),
        layout=config.info,
        data_file=Token(rundir.DATA_FILE),
        g=model.G,
        skin=0.1 * model.D,
        dump_stride=DUMP_STRIDE,
        deck=Token(rundir.DECK),
        # the per-atom columns of the grain dump, which the analysis reads
        dump_columns=DUMP_COLUMNS,
        **p.context(),
    )
    if p.engine == "liggghts":
        context["contact"] = absolute_damping_table(p, species)
    env = environment()
    template = env.get_template(p.template())

    def deck(resume: bool) -> str:
        here = dict(context, resume=resume)
        return template.render(**here, dialect=Dialect(env.get_template(dialect_file(p.engine)).make_module(here)))

    decks = {rundir.DECK: deck(resume=False)}
    if p.RESTARTABLE:
        decks[rundir.RESUME_DECK] = deck(resume=True)
    if overwrite:
        # only once the new decks are rendered: a refusal after this would leave the old run's
        # outputs gone and nothing in their place
        run.clear_outputs()
    with atomic.replacing(out / rundir.DATA_FILE) as tmp:
        config.write(tmp, f"{p.geometry} {p.name()}")
    for name, text in decks.items():
        atomic.write_text(out / name, text)
    record = dict(geometry=p.geometry, name=p.name(), params=p.as_dict(), derived=derived,
                  layout=config.info, species={str(k): v for k, v in species.items()}, versions=versions())
    record = json.loads(json.dumps(record))  # as it reads back, so that its hash is the one run and analyze see
    record[rundir.SHA256] = rundir.identity(out, record)
    atomic.write_json(out / rundir.PARAMS_FILE, record)


_EXTENDS = re.compile(r"""{%-?\s*extends\s+["']([^"']+)["']""")


def dialect_file(engine: str) -> str:
    return f"dialects/{engine}.j2"


def template_chain(cls: type[Params], engine: str = "lammps") -> list[Path]:
    """The geometry's template, every template it extends, and the engine's dialect: a change
    to any of them changes the deck (the workflow renders again when one is newer)."""
    chain, name = [], cls.template()
    while name is not None:
        path = next(p for p in (TEMPLATES / name, GEOMETRY_TEMPLATES / name) if p.exists())
        chain.append(path)
        found = _EXTENDS.search(path.read_text())
        name = found.group(1) if found else None
    return chain + [TEMPLATES / dialect_file(engine)]

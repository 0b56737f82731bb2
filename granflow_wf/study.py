"""The study as the config defines it: every run of the chosen profile, as validated params.

``config/config.yaml`` names a profile (``paper`` or ``smoke``); each profile lists geometries,
each with ``fixed`` settings and a ``sweep`` of lists whose product gives the runs. Every run is
parsed by its params class here, before Snakemake starts any job, so a bad value stops the
study with a message that names the profile, the geometry and the key.
"""
from __future__ import annotations

import itertools

from .params import ParamError, Params, geometry_class


def runs(config: dict) -> dict[str, Params]:
    """``{"couette/e0.92_P24_U10": Couette(...), ...}`` for the config's profile."""
    profile = config["profile"]
    if profile not in config["profiles"]:
        raise ParamError(f"profile = {profile!r} is not defined: choose one of {', '.join(config['profiles'])}")
    out: dict[str, Params] = {}
    for geometry, spec in config["profiles"][profile].items():
        cls = geometry_class(geometry)
        fixed, sweep = spec.get("fixed", {}) or {}, spec.get("sweep", {}) or {}
        keys = tuple(sweep)
        for combo in itertools.product(*(sweep[k] for k in keys)):
            settings = {**fixed, **dict(zip(keys, combo))}
            try:
                p = cls.parse(settings)
            except ParamError as err:
                raise ParamError(f"config profile {profile!r}, {geometry}: {err}") from None
            key = f"{geometry}/{p.name(extra=keys)}"
            if key in out:
                raise ParamError(f"config profile {profile!r}, {geometry}: two runs are both named {key}")
            out[key] = p
    return out

"""The DEM engines: one module each, one entry each in ``REGISTRY``.

Everything that names engines (the CLI's choices, the config schema's enum, the
pipeline's wildcard constraints, the cross-engine table, the default conductance laws)
derives from ``REGISTRY``. Adding an engine is one module implementing
``analysis.dem.engines.base.Engine``, its input template and one line here.
"""

from __future__ import annotations

from analysis.dem.engines import lammps, liggghts, yade
from analysis.dem.engines.base import Engine

#: Engine name → engine, in the order tables and figures show them (the first is the
#: reference of the cross-engine comparison).
REGISTRY: dict[str, Engine] = {e.name: e for e in (lammps.ENGINE, liggghts.ENGINE, yade.ENGINE)}

#: The registered engine names.
ENGINES: tuple[str, ...] = tuple(REGISTRY)

"""One engine's effective properties of the random packing (n, seed) at its DEM states."""

import json
from pathlib import Path

from script_log import logged

from analysis.dem.case import RunControl
from analysis.materials import get_material
from analysis.report.random_beds import dem_states, read_beds

with logged(snakemake.log[0]):
    p, w, d = snakemake.params, snakemake.wildcards, snakemake.params.dem
    beds = read_beds(
        snakemake.input.data,
        d["stresses"],
        int(w.n),
        int(w.seed),
        p.section,
        p.radius,
        get_material(p.material),
    )
    rows, cases = dem_states(
        beds,
        d["temperatures"],
        p.t_ref,
        engine=w.engine,
        root=Path(snakemake.output.cases),
        conductance=d["conductance"],
        control=RunControl(
            d["tolerance"], max_steps=d["max_steps"], heat_tolerance=d["heat_tolerance"]
        ),
        rtol=d["rtol"],
        compare=d["compare"],
        stress_rtol=d["stress_rtol"],
        heating_step=d["heating_step"],
        contact_mean=p.contact_mean,
        tangents=p.tangents,
        box_expansion=p.box_expansion,
    )
    with open(snakemake.output.record, "w") as f:
        json.dump({"rows": rows, "cases": cases}, f, indent=1)

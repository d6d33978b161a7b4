"""The friction study's fixed-gap states of the random packing (n, seed), μ = 0 and μ > 0."""

import json
from pathlib import Path

from script_log import logged

from analysis.dem.case import RunControl
from analysis.materials import get_material
from analysis.report.friction import friction_states
from analysis.report.random_beds import read_beds

with logged(snakemake.log[0]):
    p, w, f = snakemake.params, snakemake.wildcards, snakemake.params.friction
    beds = read_beds(
        snakemake.input.data,
        f["stresses"],
        int(w.n),
        int(w.seed),
        p.section,
        p.radius,
        get_material(p.material),
    )
    rows = friction_states(
        beds,
        engine=f["engine"],
        root=Path(snakemake.output.cases),
        friction=f["coefficient"],
        thermal_load=f["thermal_load"],
        t_ref=p.t_ref,
        strain=f["strain"],
        control=RunControl(f["tolerance"], max_steps=f["max_steps"]),
        rtol=f["rtol"],
        path=f["path"],
    )
    with open(snakemake.output.record, "w") as out:
        json.dump(rows, out, indent=1)

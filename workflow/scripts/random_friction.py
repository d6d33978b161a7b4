"""The friction study's fixed-gap states of the random packing (n, seed), μ = 0 and μ > 0."""

import json
from pathlib import Path

from script_log import logged

from analysis.dem.case import RunControl
from analysis.geometry.io import read_data
from analysis.materials import get_material
from analysis.report.friction import friction_states
from analysis.report.random_beds import packing_spec

with logged(snakemake.log[0]):
    p, w, f = snakemake.params, snakemake.wildcards, snakemake.params.friction
    material = get_material(p.material)
    beds = {
        stress: (
            read_data(path).packing,
            packing_spec(int(w.n), int(w.seed), stress, p.section, p.radius, material),
        )
        for stress, path in zip(f["stresses"], snakemake.input.data, strict=True)
    }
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
    )
    with open(snakemake.output.record, "w") as out:
        json.dump(rows, out, indent=1)

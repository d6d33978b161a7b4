"""The effective properties of the random packing (n, seed) at every state (σ, T)."""

import json

from script_log import logged

from analysis.materials import get_material
from analysis.report.random_beds import random_states, read_beds

with logged(snakemake.log[0]):
    p, w = snakemake.params, snakemake.wildcards
    beds = read_beds(
        snakemake.input.data,
        p.stresses,
        int(w.n),
        int(w.seed),
        p.section,
        p.radius,
        get_material(p.material),
    )
    rows = random_states(
        beds,
        p.temperatures,
        p.t_ref,
        p.heating_step,
        p.contact_mean,
        p.tangents,
        p.box_expansion,
        p.hold,
    )
    with open(snakemake.output[0], "w") as f:
        json.dump(rows, f, indent=1)

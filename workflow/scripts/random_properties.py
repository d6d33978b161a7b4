"""The effective properties of the random packing (n, seed) at every state (σ, T)."""

import json

from script_log import logged

from analysis.geometry.io import read_data
from analysis.materials import get_material
from analysis.report.random_beds import packing_spec, random_states

with logged(snakemake.log[0]):
    p, w = snakemake.params, snakemake.wildcards
    material = get_material(p.material)
    beds = {
        stress: (
            read_data(path).packing,
            packing_spec(int(w.n), int(w.seed), stress, p.section, p.radius, material),
        )
        for stress, path in zip(p.stresses, snakemake.input.data, strict=True)
    }
    rows = random_states(beds, p.temperatures, p.t_ref, p.heating_step, p.contact_mean)
    with open(snakemake.output[0], "w") as f:
        json.dump(rows, f, indent=1)

"""The simple-cubic chain's effective properties at every state (σ, T), the calibration."""

import json

from script_log import logged

from analysis.materials import get_material
from analysis.report.random_beds import chain_states

with logged(snakemake.log[0]):
    p = snakemake.params
    material = get_material(p.material)
    rows = chain_states(
        p.n_particles,
        p.radius,
        material,
        p.stresses,
        p.temperatures,
        p.t_ref,
        p.heating_step,
        p.contact_mean,
        p.tangents,
        p.hold,
    )
    with open(snakemake.output[0], "w") as f:
        json.dump(rows, f, indent=1)

"""The paper's claims checked again with the temperature-dependent material."""

from dataclasses import replace

from script_log import logged

from analysis.materials import get_material
from analysis.models.solve import Setup
from analysis.report.claims import ClaimLoads, claims_table

with logged(snakemake.log[0]):
    p = snakemake.params
    setup = Setup.from_config(p.setup)
    tdep = replace(setup, material=get_material(p.tdep_material))
    claims_table(tdep, ClaimLoads.from_config(p.curves, p.map)).to_csv(
        snakemake.output[0], index=False
    )

"""The paper's claims, checked under the chosen readings and every alternative, and again
with the temperature-dependent material."""

from dataclasses import replace
from pathlib import Path

from script_log import logged

from analysis.materials import get_material
from analysis.models.solve import Setup
from analysis.report.claims import (
    ClaimLoads,
    claims_by_readings,
    claims_table,
    verdict_matrix_markdown,
)

with logged(snakemake.log[0]):
    p = snakemake.params
    setup, loads = Setup.from_config(p.setup), ClaimLoads.from_config(p.curves, p.map)
    claims = claims_table(setup, loads)
    claims.to_csv(snakemake.output.claims, index=False)
    by_readings = claims_by_readings(setup, loads, claims)
    by_readings.to_csv(snakemake.output.by_readings, index=False)
    Path(snakemake.output.markdown).write_text(verdict_matrix_markdown(by_readings))
    tdep = replace(setup, material=get_material(p.tdep_material))
    claims_table(tdep, loads).to_csv(snakemake.output.tdep, index=False)

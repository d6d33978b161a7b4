"""The paper's claims, checked under the chosen readings and every alternative."""

from pathlib import Path

from script_log import logged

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
    memo = {}
    claims = claims_table(setup, loads, memo)
    claims.to_csv(snakemake.output.claims, index=False)
    by_readings = claims_by_readings(setup, loads, claims, memo=memo)
    by_readings.to_csv(snakemake.output.by_readings, index=False)
    Path(snakemake.output.markdown).write_text(verdict_matrix_markdown(by_readings))

"""Effect of the temperature-dependent material on F, Q and α̃ (analysis.report.tables)."""

from script_log import logged

from analysis.materials import get_material
from analysis.models.solve import Setup
from analysis.report.claims import paper_setup
from analysis.report.tables import material_effect

with logged(snakemake.log[0]):
    p = snakemake.params
    setup = paper_setup(Setup.from_config(p.setup))
    loads = [(e, t) for e in p.strains for t in p.thermal_loads]
    table = material_effect(setup, get_material(p.tdep_material), loads)
    table.to_csv(snakemake.output[0], index=False)

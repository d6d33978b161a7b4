"""Beyond the elastic limit: Thornton's elastic–perfectly-plastic contacts against Hertz
(analysis.report.tables.normal_law_effect)."""

from script_log import logged

from analysis.models.solve import Setup
from analysis.report.claims import paper_setup
from analysis.report.tables import normal_law_effect

with logged(snakemake.log[0]):
    p = snakemake.params
    setup = paper_setup(Setup.from_config(p.setup))
    loads = [(e, t) for e in p.strains for t in p.thermal_loads]
    normal_law_effect(setup, loads).to_csv(snakemake.output[0], index=False)

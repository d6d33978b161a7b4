# Config loading and validation, DEM case naming, parameter slices and target lists.

from pathlib import Path

from snakemake.utils import min_version, validate

from analysis.dem.api import check_engine, lattice_case
from analysis.dem.cluster import batch_resources, mpi_resources
from analysis.config import write_config_schema
from analysis.dem.engines import ENGINES
from analysis.dem.errors import EngineNotFoundError
from analysis.models.solve import Setup
from analysis.report.claims import ClaimLoads

min_version("8.20")


configfile: "config/config.yaml"


validate(
    config,
    str(
        write_config_schema(
            Path(workflow.basedir, "workflow/schemas/config.schema.yaml"),
            Path(workflow.basedir, ".snakemake/alphatilde/config.schema.yaml"),
        )
    ),
)


report: "../report/workflow.rst"


#: Software of every rule (for --sdm conda), relative to the rule files.
ENV = "../envs/alphatilde.yaml"
RESULTS = "results"
TABLES = f"{RESULTS}/tables"
FIGURES = f"{RESULTS}/figures"
LOGS = f"{RESULTS}/logs"
DEM_DIR = f"{RESULTS}/dem"

FIGURE_NAMES = (
    "fig2_force_ratio",
    "fig3_heat_ratio",
    "fig4_force_vs_strain",
    "fig5_force_vs_thermal_load",
    "fig6_heat_vs_thermal_load",
    "fig7_heat_vs_strain",
    "fig8_displacement",
    "alpha_tilde",
    "dem_validation",
    "readings_sensitivity",
    "validity_map",
)
TABLE_NAMES = (
    "model_curves",
    "ratio_map",
    "displacement_profiles",
    "alpha_tilde",
    "readings_sensitivity",
    "claims",
    "claims_by_readings",
    "claims_tdep",
    "material_effect",
    "dem_cases",
    "dem_particles",
    "validation",
)


class ConfigError(ValueError):
    """A config value that passes the schema but not a cross-key check."""


def setup_params():
    """The column shared by every model and DEM case (a params slice: reruns on change)."""
    keys = ("material", "n_particles", "radius", "t_cold", "t_ref", "readings")
    return {k: config[k] for k in keys}


def claim_loads():
    """The loads of the claims, from the curve sweeps, figure panels and map grid."""
    return ClaimLoads.from_config(config["curves"], config["map"])


def case_id(strain, delta_t):
    """Directory name of a DEM case, e.g. ``eps0.005_dT1000``."""
    return f"eps{strain:g}_dT{delta_t:g}"


def dem_loads():
    """{case id: (strain, ΔT)} of the DEM grid."""
    d = config["dem"]
    return {case_id(e, t): (e, t) for e in d["strains"] for t in d["thermal_loads"]}


def check_config():
    """Cross-key checks the schema cannot express; each message names its key."""
    for key in (
        "curves.strain",
        "curves.thermal_load",
        "map.strain",
        "map.thermal_load",
    ):
        section, name = key.split(".")
        spec = config[section][name]
        if not spec["min"] < spec["max"]:
            raise ConfigError(
                f"{key}: min ({spec['min']}) must be < max ({spec['max']})"
            )
    for key in ("figure_strains", "figure_thermal_loads"):
        low, high = config["curves"][key]
        if not low < high:
            raise ConfigError(
                f"curves.{key}: the low value {low} must be < the high {high}"
            )
    d = config["dem"]
    if len(dem_loads()) != len(d["strains"]) * len(d["thermal_loads"]):
        raise ConfigError(
            "dem.strains / dem.thermal_loads: values too close to tell apart in case names"
        )
    try:
        Setup.from_config(setup_params())
        claim_loads()
    except ValueError as exc:
        raise ConfigError(f"invalid config: {exc}") from None
    for engine in d["engines"]:
        try:
            check_engine(engine)
        except EngineNotFoundError as exc:
            raise ConfigError(
                f"dem.engines: {engine} cannot run here ({exc}); install it or remove it "
                "from dem.engines"
            ) from None
        for cid, (e, t) in dem_loads().items():
            try:
                lattice_case(engine, dem_case_params(e, t, engine))
            except ValueError as exc:
                raise ConfigError(f"dem ({engine} case {cid}): {exc}") from None


def dem_case_params(strain, delta_t, engine):
    """Typed ``DEMCase.lattice`` keyword arguments of one case (material by preset name)."""
    d = config["dem"]
    return {
        "n_particles": int(config["n_particles"]),
        "columns": [int(c) for c in d["columns"]],
        "radius": float(config["radius"]),
        "material": str(config["material"]),
        "strain": float(strain),
        "t_cold": float(config["t_cold"]),
        "t_hot": float(config["t_cold"]) + float(delta_t),
        "t_ref": float(config["t_ref"]),
        "wall": str(d["wall"]),
        "conductance": str(d["conductance"][engine]),
        "tolerance": float(d["tolerance"]),
        "max_steps": int(d["max_steps"]) or None,
    }


def dem_batches():
    """The DEM case ids in batches of ``dem.batch`` (the same for every engine)."""
    ids, size = list(dem_loads()), config["dem"]["batch"]
    return [ids[i : i + size] for i in range(0, len(ids), size)]


def dem_results():
    """Every DEM batch's list of records."""
    return [
        f"{DEM_DIR}/{engine}/batch{b}.json"
        for engine in config["dem"]["engines"]
        for b in range(len(dem_batches()))
    ]


def batch_cases(wildcards):
    """{case id: DEMCase.lattice keyword arguments} of one batch."""
    ids = dem_batches()[int(wildcards.batch)]
    loads = dem_loads()
    return {cid: dem_case_params(*loads[cid], wildcards.engine) for cid in ids}


def dem_batch_resources(wildcards):
    """``mem_mb`` and ``runtime`` of one batch from its cases' particles, steps and ranks."""
    params = batch_cases(wildcards).values()
    cases = [lattice_case(wildcards.engine, p) for p in params]
    return batch_resources(cases, config["dem"]["np"])


def table_names():
    """Every table; the cross-engine comparison needs the reference engine (the first
    registered) and another one in ``dem.engines``."""
    engines = set(config["dem"]["engines"])
    compared = ENGINES[0] in engines and len(engines) > 1
    return (*TABLE_NAMES, "cross_engine") if compared else TABLE_NAMES


def all_outputs():
    """Targets of the default target: every figure (PNG and SVG) and table."""
    figures = [f"{FIGURES}/{n}.{ext}" for n in FIGURE_NAMES for ext in ("png", "svg")]
    return [*figures, *(f"{TABLES}/{n}.csv" for n in table_names())]


check_config()


wildcard_constraints:
    engine="|".join(ENGINES),
    batch=r"[0-9]+",

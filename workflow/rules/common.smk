# Config loading and validation, DEM case naming, parameter slices and target lists.

import math
from pathlib import Path

from snakemake.utils import min_version, validate

from analysis.dem import budget
from analysis.dem.api import check_engine, lattice_case
from analysis.dem.cluster import batch_resources, mpi_resources
from analysis.config import write_config_schema
from analysis.dem.engines import ENGINES, REGISTRY
from analysis.dem.errors import EngineNotFoundError
from analysis.materials import get_material
from analysis.models.solve import Setup, check_loads
from analysis.report.claims import ClaimLoads
from analysis.report.random_beds import job_resources, packing_spec
from analysis.validation import ParameterError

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
RANDOM_DIR = f"{RESULTS}/random"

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
    "normal_law_effect",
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


def non_finite(value, key=""):
    """The first config key holding NaN or ±inf (YAML .nan/.inf pass the schema's number
    type and bounds), else None."""
    if isinstance(value, dict):
        items = ((f"{key}.{k}" if key else str(k), v) for k, v in value.items())
    elif isinstance(value, list):
        items = ((f"{key}[{i}]", v) for i, v in enumerate(value))
    else:
        return key if isinstance(value, float) and not math.isfinite(value) else None
    for sub, v in items:
        found = non_finite(v, sub)
        if found is not None:
            return found
    return None


def model_loads():
    """{config key: [(strain, ΔT), ...]} of every load a model rule solves, reduced to
    the corners of each sweep (the physical limits are monotone in ε and ΔT)."""
    c, m = config["curves"], config["map"]

    def ends(spec):
        return (spec["min"], spec["max"])

    return {
        "curves.strain/thermal_load": [
            (e, t) for e in ends(c["strain"]) for t in ends(c["thermal_load"])
        ],
        "curves.figure_strains/figure_thermal_loads": [
            (e, t) for e in c["figure_strains"] for t in c["figure_thermal_loads"]
        ],
        "curves.alpha_tilde_thermal_loads": [
            (e, t) for e in ends(c["strain"]) for t in c["alpha_tilde_thermal_loads"]
        ],
        "map": [(e, t) for e in ends(m["strain"]) for t in ends(m["thermal_load"])],
        "sensitivity_loads": [tuple(load) for load in config["sensitivity_loads"]],
        "dem.strains/thermal_loads": list(dem_loads().values()),
    }


def check_physics():
    """Every load of the config through the models' own validation (``check_loads``)."""
    t_cold, t_ref = float(config["t_cold"]), float(config["t_ref"])
    for key, loads in model_loads().items():
        wall = (
            config["dem"]["wall"]
            if key.startswith("dem")
            else config["readings"].get("wall", "same")
        )
        for strain, delta_t in loads:
            try:
                check_loads(
                    float(strain),
                    t_cold,
                    t_cold + float(delta_t),
                    t_ref,
                    n_particles=int(config["n_particles"]),
                    radius=float(config["radius"]),
                    material=Setup.from_config(setup_params()).material,
                    wall=wall,
                )
            except ValueError as exc:
                raise ConfigError(
                    f"{key} (strain {strain:g}, thermal load {delta_t:g} K): {exc}"
                ) from None


def check_dem_budget(case):
    """The DEM case within dem.max_memory_mb and dem.max_time_s (estimates, before any
    job)."""
    d = config["dem"]
    memory = int(d["max_memory_mb"] * 1e6) or None
    spheres = int(config["n_particles"]) * d["columns"][0] * d["columns"][1]
    budget.check_spheres(spheres, memory, "each DEM case (n_particles x dem.columns)")
    if case is not None:
        budget.check_time(case, int(d["np"]), float(d["max_time_s"]))


def random_stress_labels():
    """File labels of the random section's wall stresses, e.g. ``1e+06``."""
    return [f"{s:g}" for s in config["random"]["stresses"]]


def random_data_files():
    """The data files of one random packing (wildcards n, seed), one per state σ."""
    return [
        f"{RANDOM_DIR}/n{{n}}_seed{{seed}}/sigma{label}.data"
        for label in random_stress_labels()
    ]


def random_bed_files(name):
    """The file ``name`` of every random packing (n, seed): ``packings.json`` (its
    statistics, keyed by state σ) or ``properties.json`` (its effective-properties rows).
    """
    r = config["random"]
    return [
        f"{RANDOM_DIR}/n{n}_seed{seed}/{name}"
        for n in r["sizes"]
        for seed in r["seeds"]
    ]


def random_dem_files():
    """Every DEM engine's effective-properties record of the random section's DEM states."""
    d = config["random"]["dem"]
    return [
        f"{RANDOM_DIR}/n{n}_seed{seed}/{engine}.json"
        for engine in d["engines"]
        for n in d["sizes"]
        for seed in d["seeds"]
    ]


def random_subset_data(section):
    """The input function of a job over one random packing's states of ``section``
    (``dem`` or ``friction``): the data files of that section's wall stresses."""

    def data(wildcards):
        labels = [f"{s:g}" for s in config["random"][section]["stresses"]]
        return [
            f"{RANDOM_DIR}/n{wildcards.n}_seed{wildcards.seed}/sigma{label}.data"
            for label in labels
        ]

    return data


def random_dem_params(wildcards):
    """Typed settings of one engine's DEM states (``random_beds.dem_states``)."""
    d = config["random"]["dem"]
    t_ref = float(config["t_ref"])
    return {
        "stresses": [float(s) for s in d["stresses"]],
        "temperatures": [t_ref + float(dt) for dt in d["thermal_loads"]],
        "conductance": str(config["dem"]["conductance"][wildcards.engine]),
        "tolerance": float(d["tolerance"]),
        "heat_tolerance": (
            None if d["heat_tolerance"] is None else float(d["heat_tolerance"])
        ),
        "stress_rtol": float(d["stress_rtol"]),
        "rtol": float(d["rtol"]),
        "compare": str(d["compare"]),
        "max_steps": int(d["max_steps"]) or None,
        "heating_step": dem_heating_step(),
    }


def dem_heating_step():
    """The DEM states' heating step [K]: random.dem.heating_step, else random.heating_step."""
    r = config["random"]
    step = r["dem"]["heating_step"]
    return float(r["heating_step"] if step is None else step)


def random_friction_files():
    """Every friction record of the random section's friction states (none if disabled)."""
    r = config["random"]
    f = r["friction"]
    if not (r["enabled"] and f["enabled"]):
        return []
    return [
        f"{RANDOM_DIR}/n{n}_seed{seed}/friction.json"
        for n in f["sizes"]
        for seed in f["seeds"]
    ]


def random_friction_params():
    """Typed settings of the friction study (``friction.friction_states``)."""
    f = config["random"]["friction"]
    return {
        "stresses": [float(s) for s in f["stresses"]],
        "engine": str(f["engine"]),
        "path": str(f["path"]),
        "coefficient": float(f["coefficient"]),
        "thermal_load": float(f["thermal_load"]),
        "strain": float(f["strain"]),
        "tolerance": float(f["tolerance"]),
        "rtol": float(f["rtol"]),
        "max_steps": int(f["max_steps"]) or None,
    }


def random_resources(kind=None):
    """``mem_mb`` and ``runtime`` (minutes) of a random-packing job of ``kind``
    (``packing``, ``properties``, ``friction``: one DEM state's runs per σ in the friction
    engine, or None: the DEM job of the ``engine`` wildcard) from its n and the section's
    states (``analysis.report.random_beds.job_resources``)."""
    r = config["random"]

    def of(key):
        def get(wildcards):
            job = kind or wildcards.engine
            stresses, heatings = {
                "packing": (r["stresses"], [0.0]),
                "properties": (r["stresses"], r["thermal_loads"]),
                "friction": (r["friction"]["stresses"], [0.0]),
            }.get(job, (r["dem"]["stresses"], r["dem"]["thermal_loads"]))
            if job == "friction":
                job = r["friction"]["engine"]
            return job_resources(
                job,
                int(wildcards.n),
                len(stresses),
                [float(t) for t in heatings],
                (
                    float(r["heating_step"])
                    if job in ("packing", "properties")
                    else dem_heating_step()
                ),
                str(r["tangents"]),
            )[key]

        return get

    return {"mem_mb": of("mem_mb"), "runtime": of("runtime")}


def random_bed_params():
    """What a random packing is made of (a params slice: the generation keys only)."""
    r = config["random"]
    return {
        "section": {k: r[k] for k in ("polydispersity", "size_ratio", "jamming")},
        "radius": config["radius"],
        "material": config["material"],
    }


def random_state_params():
    """The network states (σ, T) of the random section (T = t_ref + ΔT), their heating
    step and the measurement's choices (``random_measure_params``)."""
    r, t_ref = config["random"], float(config["t_ref"])
    return {
        "stresses": [float(s) for s in r["stresses"]],
        "temperatures": [t_ref + float(dt) for dt in r["thermal_loads"]],
        "heating_step": float(r["heating_step"]),
        "hold": str(r["hold"]),
        **random_measure_params(),
    }


def random_measure_params():
    """T_ref and the measurement's choices shared by the network and DEM states (the DEM
    states and their heating step are ``random_dem_params``)."""
    r = config["random"]
    return {
        "t_ref": float(config["t_ref"]),
        "contact_mean": str(r["contact_mean"]),
        "tangents": str(r["tangents"]),
    }


def random_box_expansion():
    """α_box [1/K] of the random beds' lateral box (the chain rows have no such box)."""
    return float(config["random"]["box_expansion"])


def check_random():
    """The random section's packings through the generator's own refusals (the stress
    range in units of the material's E*), one material with constant properties."""
    r = config["random"]
    if not r["enabled"]:
        return
    material = get_material(str(config["material"]))
    if material.temperature_dependent:
        raise ConfigError(
            f"random: material {material.name} is temperature-dependent; the random beds' "
            "effective properties need constant properties (304ss), or set random.enabled: false"
        )
    if len(set(random_stress_labels())) != len(r["stresses"]):
        raise ConfigError(
            "random.stresses: values too close to tell apart in file names"
        )
    for i, stress in enumerate(r["stresses"]):
        try:
            packing_spec(
                min(r["sizes"]),
                r["seeds"][0],
                float(stress),
                random_bed_params()["section"],
                float(config["radius"]),
                material,
            )
        except ParameterError as exc:
            raise ConfigError(f"random.stresses[{i}]: {exc}") from None
    check_random_friction(r)
    d = r["dem"]
    if not d["engines"]:
        return
    if r["hold"] != "search":
        raise ConfigError(
            f"random.hold: {r['hold']} is the network solver's own (no engine holds a dead "
            "load), and the DEM rows must follow the network rows' path: set random.hold: "
            "search or random.dem.engines: []"
        )
    check_random_subset(r, "dem", ("sizes", "seeds", "stresses", "thermal_loads"))
    if not d["stress_rtol"] >= 10 * d["tolerance"]:
        raise ConfigError(
            f"random.dem.stress_rtol: {d['stress_rtol']:g} must be >= 10 x "
            f"random.dem.tolerance ({10 * d['tolerance']:g}): the wall stress cannot be "
            "matched closer than the steady state's precision"
        )
    for engine in d["engines"]:
        try:
            check_engine(engine)
        except EngineNotFoundError as exc:
            raise ConfigError(
                f"random.dem.engines: {engine} cannot run here ({exc}); install it or "
                "remove it from random.dem.engines"
            ) from None


def check_random_subset(r, section, keys):
    """Every value of ``random.<section>.<key>`` one of ``random.<key>``'s."""
    for key in keys:
        extra = [v for v in r[section][key] if v not in r[key]]
        if extra:
            raise ConfigError(
                f"random.{section}.{key}: {extra[0]} is not one of random.{key} {r[key]}"
            )


def check_random_friction(r):
    """The friction study's states among the random section's, its engine (one that models
    friction: the schema) one that follows its heating path with friction and runs here.
    """
    f = r["friction"]
    if not f["enabled"]:
        return
    check_random_subset(r, "friction", ("sizes", "seeds", "stresses"))
    paths = REGISTRY[f["engine"]].friction_paths
    if f["path"] not in paths:
        raise ConfigError(
            f"random.friction.path: {f['path']} is not a path {f['engine']} follows with "
            f"friction (it keeps the contacts' tangential history on: {', '.join(paths)}); "
            "set random.friction.path or random.friction.engine"
        )
    try:
        check_engine(f["engine"])
    except EngineNotFoundError as exc:
        raise ConfigError(
            f"random.friction.engine: {f['engine']} cannot run here ({exc}); install it "
            "or set random.friction.enabled: false"
        ) from None


def check_config():
    """Cross-key checks the schema cannot express; each message names its key."""
    bad = non_finite(config)
    if bad is not None:
        raise ConfigError(f"{bad}: must be a finite number (NaN and inf are refused)")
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
    check_physics()
    check_random()
    if d["engines"]:
        try:
            check_dem_budget(None)
        except ValueError as exc:
            raise ConfigError(f"dem.columns / n_particles: {exc}") from None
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
                check_dem_budget(lattice_case(engine, dem_case_params(e, t, engine)))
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


def profile_loads():
    """The (ε, ΔT) of the displacement profiles (Fig 8): every figure strain at the
    largest figure thermal load."""
    curves = config["curves"]
    return [[e, max(curves["figure_thermal_loads"])] for e in curves["figure_strains"]]


#: For each figure: its function's table arguments (argument name → table name) and options.
FIGURE_SPECS = {
    "fig2_force_ratio": {
        "tables": {"ratio": "ratio_map", "validation": "validation"},
        "options": {},
    },
    "fig3_heat_ratio": {
        "tables": {"ratio": "ratio_map", "validation": "validation"},
        "options": {"conductance": config["readings"]["conductance"]},
    },
    "fig4_force_vs_strain": {
        "tables": {"curves": "model_curves", "dem": "dem_cases"},
        "options": {"thermal_loads": config["curves"]["figure_thermal_loads"]},
    },
    "fig5_force_vs_thermal_load": {
        "tables": {"curves": "model_curves", "dem": "dem_cases"},
        "options": {"strains": config["curves"]["figure_strains"]},
    },
    "fig6_heat_vs_thermal_load": {
        "tables": {"curves": "model_curves", "dem": "dem_cases"},
        "options": {
            "strains": config["curves"]["figure_strains"],
            "conductance": config["readings"]["conductance"],
        },
    },
    "fig7_heat_vs_strain": {
        "tables": {"curves": "model_curves", "dem": "dem_cases"},
        "options": {
            "thermal_loads": config["curves"]["figure_thermal_loads"],
            "conductance": config["readings"]["conductance"],
        },
    },
    "fig8_displacement": {
        "tables": {
            "profiles": "displacement_profiles",
            "dem_particles": "dem_particles",
        },
        "options": {"loads": profile_loads()},
    },
    "alpha_tilde": {"tables": {"alpha": "alpha_tilde"}, "options": {}},
    "dem_validation": {"tables": {"validation": "validation"}, "options": {}},
    "readings_sensitivity": {
        "tables": {"sensitivity": "readings_sensitivity"},
        "options": {},
    },
    "validity_map": {"tables": {"ratio": "ratio_map"}, "options": {}},
}
if config["random"]["enabled"]:
    FIGURE_SPECS["random_beds"] = {
        "tables": {"properties": "effective_properties"},
        "options": {"contact_mean": str(config["random"]["contact_mean"])},
    }
    if config["random"]["friction"]["enabled"]:
        FIGURE_SPECS["random_beds"]["tables"]["friction"] = "friction_effect"


def figure_outputs():
    """``<name>_png`` (in the report, with its caption) and ``<name>_svg`` per figure."""
    out = {}
    for name in FIGURE_SPECS:
        out[f"{name}_png"] = report(
            f"{FIGURES}/{name}.png",
            caption=f"../report/{name}.rst",
            category="Figures",
        )
        out[f"{name}_svg"] = f"{FIGURES}/{name}.svg"
    return out


def table_names():
    """Every table; the cross-engine comparison needs the reference engine (the first
    registered) and another one in ``dem.engines``."""
    engines = set(config["dem"]["engines"])
    compared = ENGINES[0] in engines and len(engines) > 1
    names = (*TABLE_NAMES, "cross_engine") if compared else TABLE_NAMES
    if config["random"]["enabled"]:
        names = (
            *names,
            "random_packings",
            "effective_properties",
            "rearrangements",
            "claims_random",
        )
        if config["random"]["friction"]["enabled"]:
            names = (*names, "friction_effect")
    return names


def all_outputs():
    """Targets of the default target: every figure (PNG and SVG, ``FIGURE_SPECS`` of
    figures.smk) and table."""
    figures = [f"{FIGURES}/{n}.{ext}" for n in FIGURE_SPECS for ext in ("png", "svg")]
    return [*figures, *(f"{TABLES}/{n}.csv" for n in table_names())]


# Once, in the main process: every job's own process reads the workflow again, and the
# checks (every DEM case through its engine's refusals) would cost each job seconds.
if workflow.is_main_process:
    check_config()


wildcard_constraints:
    engine="|".join(ENGINES),
    batch=r"[0-9]+",
    n=r"[0-9]+",
    seed=r"[0-9]+",

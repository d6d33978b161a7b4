$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the alphatilde workflow. SI units throughout; the thermal load is
  ΔT = T2 − T1 with the cold wall T1 = t_cold fixed and the hot wall at T2 = T1 + ΔT.
type: object
additionalProperties: false
properties:
  material:
    description: >-
      Particle material, a preset of analysis.materials.MATERIALS (the allowed names are
      filled in from it when the workflow loads): 304ss (constant properties, the
      paper's), 304ss-t (temperature-dependent k, thermal strain, E and yield strength;
      models only, the DEM engines refuse it), 304ss-alpha-t (only the thermal strain
      tabulated; models and DEM).
    type: string
    default: "304ss"
  n_particles:
    description: Spheres per column N (the paper's chain, Fig 1).
    type: integer
    minimum: 1
    maximum: 1000
    default: 10
  radius:
    description: >-
      Reference radius R_ref [m] of the spheres at t_ref (analysis.models.solve.RADIUS_RANGE_M:
      below 1 µm the Hertz constants and the DEM time step underflow).
    type: number
    minimum: 1.0e-6
    maximum: 1.0
    default: 1.0e-3
  t_cold:
    description: Temperature T1 [K] of the cold wall at x = 0.
    type: number
    exclusiveMinimum: 0
    maximum: 5000
    default: 300.0
  t_ref:
    description: Reference temperature T_ref [K] at which the radius equals R_ref.
    type: number
    exclusiveMinimum: 0
    maximum: 5000
    default: 300.0
  readings:
    description: >-
      How the paper's ambiguous or misprinted equations are read by the models
      (analysis.readings; docs/assumptions.md gives the reasons for each default).
    type: object
    additionalProperties: false
    default: {}
    properties:
      conductance:
        description: Contact conductance law of the PMA (analysis.contact.CONDUCTANCE_LAWS).
        type: string
        enum: ["batchelor-obrien", "eq8-printed", "arithmetic", "liggghts"]
        default: "batchelor-obrien"
      wall:
        description: Wall model of the PMA, a flat wall of the particle material or rigid.
        type: string
        enum: ["same", "rigid"]
        default: "same"
      packing_fraction:
        description: Reading of the packing fraction "π/6(1 − ε)".
        type: string
        enum: ["printed", "compacted", "undeformed"]
        default: "printed"
      modulus:
        description: Modulus multiplying ε in the 1D continuum law.
        type: string
        enum: ["lambda+2mu", "lambda+mu"]
        default: "lambda+2mu"
      eq18_temperature:
        description: Temperature term of Eq 18.
        type: string
        enum: ["T-Tref", "printed"]
        default: "T-Tref"
      alpha_tilde:
        description: Form of α̃ used by the Improved-CMA, Eq 22 or its first-order form Eq 23.
        type: string
        enum: ["eq22", "eq23"]
        default: "eq22"
      continuum_length:
        description: Length over which the continuum heat flux takes the temperature drop.
        type: string
        enum: ["initial", "current"]
        default: "initial"
      coordination:
        description: Coordination number Z of the effective-medium properties.
        type: number
        exclusiveMinimum: 0
        maximum: 12
        default: 6.0
  curves:
    description: Sweeps of the model curves (Figs 4–8 and α̃).
    type: object
    additionalProperties: false
    default: {}
    properties:
      strain:
        description: Strain sweep of Figs 4 and 7, numpy.linspace(min, max, n).
        type: object
        additionalProperties: false
        default: {}
        properties:
          min:
            description: Smallest strain of the sweep.
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 0.001
          max:
            description: Largest strain of the sweep.
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 0.05
          n:
            description: Number of strains in the sweep.
            type: integer
            minimum: 2
            maximum: 2000
            default: 50
      thermal_load:
        description: Thermal-load sweep ΔT [K] of Figs 5 and 6, numpy.linspace(min, max, n).
        type: object
        additionalProperties: false
        default: {}
        properties:
          min:
            description: Smallest thermal load ΔT [K].
            type: number
            minimum: 0
            maximum: 5000
            default: 0.0
          max:
            description: Largest thermal load ΔT [K].
            type: number
            minimum: 0
            maximum: 5000
            default: 1000.0
          n:
            description: Number of thermal loads in the sweep.
            type: integer
            minimum: 2
            maximum: 2000
            default: 51
      figure_thermal_loads:
        description: The low and high ΔT [K] of the panels (a) and (b) of Figs 4 and 7; the high one is also Fig 8's.
        type: array
        minItems: 2
        maxItems: 2
        default: [40.0, 1000.0]
        items:
          description: A thermal load ΔT [K].
          type: number
          exclusiveMinimum: 0
          maximum: 5000
      figure_strains:
        description: The low and high strains of the panels (a) and (b) of Figs 5, 6 and 8.
        type: array
        minItems: 2
        maxItems: 2
        default: [0.005, 0.05]
        items:
          description: A compaction strain.
          type: number
          exclusiveMinimum: 0
          exclusiveMaximum: 1
      alpha_tilde_thermal_loads:
        description: Thermal loads ΔT [K] of the α̃(σ, T)/α curves.
        type: array
        minItems: 1
        maxItems: 20
        default: [40.0, 250.0, 500.0, 1000.0]
        items:
          description: A thermal load ΔT [K].
          type: number
          minimum: 0
          maximum: 5000
  map:
    description: The ε × ΔT grid of the CMA/PMA ratio maps (Figs 2 and 3).
    type: object
    additionalProperties: false
    default: {}
    properties:
      strain:
        description: Strains of the grid, numpy.linspace(min, max, n).
        type: object
        additionalProperties: false
        default: {}
        properties:
          min:
            description: Smallest strain of the grid.
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 0.001
          max:
            description: Largest strain of the grid.
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 0.05
          n:
            description: Number of strains of the grid.
            type: integer
            minimum: 2
            maximum: 500
            default: 50
      thermal_load:
        description: Thermal loads ΔT [K] of the grid, numpy.linspace(min, max, n).
        type: object
        additionalProperties: false
        default: {}
        properties:
          min:
            description: Smallest thermal load ΔT [K] of the grid.
            type: number
            minimum: 0
            maximum: 5000
            default: 0.0
          max:
            description: Largest thermal load ΔT [K] of the grid.
            type: number
            minimum: 0
            maximum: 5000
            default: 1000.0
          n:
            description: Number of thermal loads of the grid.
            type: integer
            minimum: 2
            maximum: 500
            default: 51
  sensitivity_loads:
    description: Loads (ε, ΔT [K]) at which the readings-sensitivity figure compares every alternative reading.
    type: array
    minItems: 1
    maxItems: 8
    default: [[0.005, 40.0], [0.005, 1000.0], [0.05, 40.0], [0.05, 1000.0]]
    items:
      description: One load as [strain, thermal load ΔT in K].
      type: array
      minItems: 2
      maxItems: 2
      prefixItems:
        - description: Compaction strain.
          type: number
          exclusiveMinimum: 0
          exclusiveMaximum: 1
        - description: Thermal load ΔT [K].
          type: number
          minimum: 0
          maximum: 5000
  dem:
    description: >-
      DEM cases: every engine runs every (strain, thermal load) pair of the grid below on
      the column above (material, n_particles, radius, t_cold, t_ref).
    type: object
    additionalProperties: false
    default: {}
    properties:
      engines:
        description: >-
          DEM engines to run (empty for a model-only run); the allowed names and the
          default (every registered engine) are filled in from
          analysis.dem.engines.REGISTRY when the workflow loads.
        type: array
        uniqueItems: true
        minItems: 0
        items:
          description: A DEM engine (a name of analysis.dem.engines.REGISTRY).
          type: string
      strains:
        description: Compaction strains of the DEM cases.
        type: array
        uniqueItems: true
        minItems: 1
        maxItems: 50
        default: [0.002, 0.005, 0.02, 0.05]
        items:
          description: A compaction strain.
          type: number
          exclusiveMinimum: 0
          exclusiveMaximum: 1
      thermal_loads:
        description: Thermal loads ΔT [K] of the DEM cases.
        type: array
        uniqueItems: true
        minItems: 1
        maxItems: 50
        default: [0.0, 40.0, 500.0, 1000.0]
        items:
          description: A thermal load ΔT [K].
          type: number
          minimum: 0
          maximum: 5000
      columns:
        description: Columns (ny, nz) of the simple cubic bed, periodic laterally.
        type: array
        minItems: 2
        maxItems: 2
        default: [1, 1]
        items:
          description: Columns along one lateral direction.
          type: integer
          minimum: 1
          maximum: 1000
      wall:
        description: Wall model of the DEM cases (and of their PMA reference).
        type: string
        enum: ["same", "rigid"]
        default: "same"
      conductance:
        description: >-
          Contact conductance law of each engine's cases (and of their PMA reference),
          one key per engine; the keys, the laws each engine can represent and the
          defaults (each engine's own law) are filled in from
          analysis.dem.engines.REGISTRY when the workflow loads.
        type: object
        additionalProperties: false
        default: {}
      tolerance:
        description: Convergence tolerance of the DEM steady state (relative window change and wall imbalances).
        type: number
        minimum: 1.0e-12
        exclusiveMaximum: 1
        default: 1.0e-6
      max_steps:
        description: Step limit of a DEM case; 0 for the automatic limit (200 slowest relaxation times).
        type: integer
        minimum: 0
        maximum: 1000000000
        default: 0
      batch:
        description: >-
          DEM cases per pipeline job: a job runs its cases one after the other in one
          process (one record per case, resumable per case); fewer, larger jobs cost less
          overhead, more jobs run in parallel.
        type: integer
        minimum: 1
        maximum: 10000
        default: 16
      np:
        description: MPI ranks per DEM case (mpiexec -np); raise for large beds.
        type: integer
        minimum: 1
        maximum: 4096
        default: 1
      max_memory_mb:
        description: >-
          Memory budget [MB] of one DEM case; a case estimated above it (analysis.dem.budget,
          20 kB per sphere) is refused when the workflow loads. 0 for the memory available then.
        type: number
        minimum: 0
        maximum: 1.0e+8
        default: 0
      max_time_s:
        description: >-
          Time budget [s] of one DEM case; a case whose step limit is estimated to take longer
          (analysis.dem.budget) is refused when the workflow loads.
        type: number
        exclusiveMinimum: 0
        maximum: 3.0e+7
        default: 86400
      validation:
        description: >-
          How a DEM result is judged against its PMA reference (results/tables/validation.csv).
        type: object
        additionalProperties: false
        default: {}
        properties:
          tolerance:
            description: >-
              Largest relative error of F, Q, T and u against the PMA (err_force, err_heat,
              err_temperature, err_position) a DEM case may have.
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 1.0e-4
          on_failure:
            description: >-
              fail: a case beyond the tolerance fails the run, naming the case, the quantity and
              both numbers; flag: the row is kept with flagged = true and the reason in flag.
            type: string
            enum: ["fail", "flag"]
            default: "fail"
  random:
    description: >-
      Random consolidated packings (analysis.geometry.generate) beside the simple-cubic
      chain: one packing per (n, seed) consolidated to each state's σ, its effective properties (β, α̃ by the Eqs 17–22
      construction, thermal stress coefficient, oedometric stiffness, k_eff; network solver)
      at every state (σ, T = t_ref + ΔT), and the chain of n_particles spheres at the same
      states through the same measurement (results/tables/effective_properties.csv). The
      material is the column's (constant properties only); R̄ is radius.
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: Run the random-packing rules (false leaves their table, figure and claims out).
        type: boolean
        default: true
      sizes:
        description: >-
          Numbers of spheres n of the packings (below about 30 the generator's lateral-width
          check refuses a bed; the generation time grows faster than n: docs/random-packings.md).
        type: array
        uniqueItems: true
        minItems: 1
        maxItems: 10
        default: [30]
        items:
          description: Spheres in one packing.
          type: integer
          minimum: 30
          maximum: 10000
      seeds:
        description: Seeds of numpy.random.default_rng, one packing per seed and size.
        type: array
        uniqueItems: true
        minItems: 1
        maxItems: 1000
        default: [1, 2, 3, 4, 5]
        items:
          description: A seed.
          type: integer
          minimum: 0
          maximum: 4294967295
      polydispersity:
        description: Radii uniform in R̄(1 ± p) (per species); 0 is monodisperse.
        type: number
        minimum: 0
        exclusiveMaximum: 0.5
        default: 0.1
      size_ratio:
        description: R_large/R_small of a 50:50 bidisperse bed, or null for one species.
        type: ["number", "null"]
        exclusiveMinimum: 1
        maximum: 3
        default: null
      jamming:
        description: >-
          How each packing's jamming gap L_J (and so its strain ε = 1 − L/L_J) is found:
          unload (a copy of the loaded bed unloaded to 1e-7 E*) or skip (no L_J: the
          jamming_gap_m and strain columns are empty; the packings are the same bit for
          bit, and the unloading, the longest part of the generation at n ≥ 1000, is saved).
        type: string
        enum: ["unload", "skip"]
        default: unload
      stresses:
        description: >-
          Wall stresses σ [Pa] of the states, each within 1e-7 to 1e-2 E* of the material
          (checked when the workflow loads); each packing is generated at each σ (the same
          seed and jammed start, loaded to σ).
        type: array
        uniqueItems: true
        minItems: 1
        maxItems: 20
        default: [1.0e+6, 1.0e+7, 1.0e+8]
        items:
          description: A wall stress σ [Pa] (the material's E* bounds it further).
          type: number
          exclusiveMinimum: 0
          maximum: 1.0e+10
      thermal_loads:
        description: >-
          Uniform heatings ΔT = T − t_ref [K] of the states (β and α̃ are secants over ΔT at
          constant σ, on the constant-σ heating path of steps of at most heating_step); the
          tangent properties are taken at t_ref.
        type: array
        uniqueItems: true
        minItems: 1
        maxItems: 10
        default: [40.0]
        items:
          description: A heating ΔT [K].
          type: number
          exclusiveMinimum: 0
          maximum: 5000
      heating_step:
        description: >-
          Largest temperature step [K] of the constant-σ heating path from t_ref to each
          state's T (each step's state found from the previous one; docs/assumptions.md RB8).
        type: number
        exclusiveMinimum: 0
        maximum: 5000
        default: 50.0
      hold:
        description: >-
          How the constant-σ states of the network rows hold σ (docs/assumptions.md RB8; the
          column stress_hold): search (a servo: every state at a fixed gap, the gap found
          by a secant search, snapping where σ(L) jumps; what the DEM rows do) or dead-load
          (the hot wall under the load σA as one more unknown of the network solver: each
          state one descent of the enthalpy, a loaded dilatometer; network only, so
          random.dem.engines must be empty).
        type: string
        enum: [search, dead-load]
        default: search
      contact_mean:
        description: >-
          How the contact strain ε_c of the α̃ construction averages over the closed pair
          contacts (docs/assumptions.md RB10): force (weighted by each contact's Hertz force,
          so contacts opening or closing at zero force do not move it) or number (the plain
          mean, which marginal contacts decide at 1e-3 for n ≥ 500).
        type: string
        enum: [force, number]
        default: force
      tangents:
        description: >-
          Which constant-σ state the tangents (∂σ/∂T)_L, (∂σ/∂ε)_T and k_eff of a row (σ, T)
          are taken at (docs/assumptions.md RB12; the column tangent_temperature_K says):
          reference (the state at t_ref, the same for every T of a σ) or state (the heated
          state at T itself: three more solves or engine runs per state).
        type: string
        enum: [reference, state]
        default: reference
      box_expansion:
        description: >-
          Thermal expansion coefficient α_box [1/K] of the random beds' lateral (periodic)
          box on the heating path (docs/assumptions.md RB13; the column
          box_expansion_per_K): each state at T has the width W_ref[1 + α_box(T − t_ref)],
          its σ the wall force over that cross-section. 0: a laterally rigid container that
          does not expand; the material's α: one that grows with the grains (β = α then).
        type: number
        minimum: -1.0e-4
        maximum: 1.0e-4
        default: 0.0
      dem:
        description: >-
          Random states measured again in DEM engines: every steady state of the
          measurement (the constant-σ states, the tangent increments) run in the engine to
          its steady state from the same start along the same path
          (analysis.report.random_beds.dem_states), each row beside the network solver's
          measurement with the engine's conductance law (dem.conductance); a row whose
          largest relative difference exceeds rtol stops the job.
        type: object
        additionalProperties: false
        default: {}
        properties:
          engines:
            description: >-
              Engines measuring the DEM states (empty for none); the allowed names are
              filled in from analysis.dem.engines.REGISTRY when the workflow loads.
            type: array
            uniqueItems: true
            minItems: 0
            maxItems: 3
            default: ["lammps", "liggghts"]
            items:
              description: An engine name.
              type: string
          sizes:
            description: Sizes n of the DEM states (each one of random.sizes).
            type: array
            uniqueItems: true
            minItems: 1
            maxItems: 10
            default: [30]
            items:
              description: Spheres in one packing.
              type: integer
              minimum: 30
              maximum: 10000
          seeds:
            description: Seeds of the DEM states (each one of random.seeds).
            type: array
            uniqueItems: true
            minItems: 1
            maxItems: 1000
            default: [1]
            items:
              description: A seed.
              type: integer
              minimum: 0
              maximum: 4294967295
          stresses:
            description: Wall stresses σ [Pa] of the DEM states (each one of random.stresses).
            type: array
            uniqueItems: true
            minItems: 1
            maxItems: 20
            default: [1.0e+6]
            items:
              description: A wall stress σ [Pa].
              type: number
              exclusiveMinimum: 0
              maximum: 1.0e+10
          thermal_loads:
            description: >-
              Heatings ΔT [K] of the DEM states (each one of random.thermal_loads; a large
              ΔT multiplies the engine runs by its heating steps).
            type: array
            uniqueItems: true
            minItems: 1
            maxItems: 10
            default: [40.0]
            items:
              description: A heating ΔT [K].
              type: number
              exclusiveMinimum: 0
              maximum: 5000
          tolerance:
            description: >-
              Convergence tolerance of each DEM steady state (RunControl.tolerance); the
              finite-difference properties need it well below the 1e-6 of the lattice cases.
            type: number
            minimum: 1.0e-12
            maximum: 1.0e-6
            default: 1.0e-9
          heat_tolerance:
            description: >-
              Tolerance of the heat measures alone (window change and wall imbalance of the
              heat flow; RunControl.heat_tolerance); null: random.dem.tolerance. A heat
              balance can stall above a force tolerance the stiffness needs (LIGGGHTS at
              100 MPa: docs/random-packings.md).
            type: ["number", "null"]
            minimum: 1.0e-12
            maximum: 1.0e-6
            default: null
          stress_rtol:
            description: >-
              Relative tolerance of the wall stress σ each DEM constant-σ state is matched to
              (keep it above the steady state's own precision, about 20 x tolerance).
            type: number
            minimum: 1.0e-10
            maximum: 1.0e-3
            default: 1.0e-5
          rtol:
            description: >-
              Largest relative difference of a DEM row's measured properties from the network
              solver's row of the same packing, state and laws; beyond it the job fails (under
              compare measurement) or the row records the paths' fork (under states).
            type: number
            exclusiveMinimum: 0
            maximum: 0.1
            default: 1.0e-4
          compare:
            description: >-
              What a DEM row must meet (docs/assumptions.md RB14): measurement, its measured
              properties those of the network solver's measurement within rtol (else the job
              fails, naming the first engine state that is not the solver's from its start);
              states, every engine steady state a steady state of the network model within
              1e-5 (re-solved from the engine's final positions; else the job fails), the
              properties' difference reported in network_deviation and, beyond rtol, the
              first fork of the two paths in path_fork (a bed with two steady states within
              reach of one start, which the engine's dynamics and the solver's relaxation can
              take apart).
            type: string
            enum: ["measurement", "states"]
            default: measurement
          max_steps:
            description: >-
              Step limit of each DEM steady state; 0 for the automatic limit (200 slowest
              relaxation times of the contact-network estimate: the main job's n = 30 states
              take 160-17 820 steps against automatic limits of 30 240-37 500; larger beds
              not checked).
            type: integer
            minimum: 0
            maximum: 1000000000
            default: 3000000
          heating_step:
            description: >-
              Largest temperature step [K] of the DEM states' constant-σ heating path, in
              the engines and in the network reference they are compared with, or null for
              random.heating_step. A finer path keeps each engine relaxation near the
              solver's branch: at n = 500, 10 MPa one 50 K step failed in LAMMPS and 10 K
              steps met the network solver to 4.4e-6 (seed 2) and 3.5e-5 (seed 3) in both
              engines (docs/random-packings.md "n = 500").
            type: ["number", "null"]
            exclusiveMinimum: 0
            maximum: 5000
            default: null
      friction:
        description: >-
          DEM-only friction study (analysis.report.friction; no exact reference for μ > 0):
          each listed packing at each listed σ runs three fixed-gap steady states (T_ref,
          T_ref + thermal_load, T_ref squeezed by strain) with μ = 0 and μ = coefficient in
          a friction engine, giving (∂σ/∂T)_L, (∂σ/∂ε)_T and their ratio, the tangent β; the
          μ = 0 rows are checked against the network solver's states (beyond rtol the job
          fails).
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled:
            description: Run the friction study (results/tables/friction_effect.csv).
            type: boolean
            default: true
          coefficient:
            description: Coulomb friction coefficient μ of the frictional runs (Laws.friction).
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.3
          engine:
            description: >-
              Engine of the runs; one that models friction (the allowed names are filled in
              from analysis.dem.engines.REGISTRY when the workflow loads).
            type: string
            default: lammps
          path:
            description: >-
              Heating path of the hot state: quasi-static (hold at T_ref, ramp, hold) or
              sudden (the particles at T_ref + thermal_load from the first step); the engine
              must keep the contacts' tangential history on it (LIGGGHTS: sudden only).
            type: string
            enum: [quasi-static, sudden]
            default: quasi-static
          sizes:
            description: Sizes n of the friction states (each one of random.sizes).
            type: array
            uniqueItems: true
            minItems: 1
            maxItems: 10
            default: [30]
            items:
              description: Spheres in one packing.
              type: integer
              minimum: 30
              maximum: 10000
          seeds:
            description: Seeds of the friction states (each one of random.seeds).
            type: array
            uniqueItems: true
            minItems: 1
            maxItems: 1000
            default: [1]
            items:
              description: A seed.
              type: integer
              minimum: 0
              maximum: 4294967295
          stresses:
            description: Wall stresses σ [Pa] of the friction states (each one of random.stresses).
            type: array
            uniqueItems: true
            minItems: 1
            maxItems: 20
            default: [1.0e+6]
            items:
              description: A wall stress σ [Pa].
              type: number
              exclusiveMinimum: 0
              maximum: 1.0e+10
          thermal_load:
            description: >-
              Uniform heating ΔT [K] of the fixed-gap hot state ((∂σ/∂T)_L's step; the
              default is the effective-properties table's tangent step).
            type: number
            exclusiveMinimum: 0
            maximum: 1000
            default: 1.0
          strain:
            description: >-
              Strain δ of the squeezed state ((∂σ/∂ε)_T's step, x scaled by 1 − δ; ten times
              the effective-properties table's step, which at 100 MPa moves σ by only 5e-5
              and leaves the frictionless check at 2e-4 from the network solver).
            type: number
            minimum: 1.0e-7
            maximum: 1.0e-2
            default: 1.0e-5
          tolerance:
            description: Convergence tolerance of each steady state (RunControl.tolerance).
            type: number
            minimum: 1.0e-12
            maximum: 1.0e-6
            default: 1.0e-9
          rtol:
            description: >-
              Largest relative difference of a μ = 0 row's three properties from the network
              solver's states; beyond it the job fails.
            type: number
            exclusiveMinimum: 0
            maximum: 0.1
            default: 1.0e-4
          max_steps:
            description: Step limit of each steady state; 0 for the automatic limit.
            type: integer
            minimum: 0
            maximum: 1000000000
            default: 3000000

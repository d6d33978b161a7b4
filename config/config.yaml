# Default configuration of the alphatilde workflow (the paper's setup, Sec 2.3).
# Every key is described, with its type, range and default, in
# workflow/schemas/config.schema.yaml. SI units; ΔT = T2 − T1 with T1 = t_cold fixed.
material: "304ss"
n_particles: 10
radius: 1.0e-3
t_cold: 300.0
t_ref: 300.0

readings:
  conductance: "batchelor-obrien"
  wall: "same"
  packing_fraction: "printed"
  modulus: "lambda+2mu"
  eq18_temperature: "T-Tref"
  alpha_tilde: "eq22"
  continuum_length: "initial"
  coordination: 6.0

curves:
  strain: {min: 0.001, max: 0.05, n: 50}
  thermal_load: {min: 0.0, max: 1000.0, n: 51}
  figure_thermal_loads: [40.0, 1000.0]
  figure_strains: [0.005, 0.05]
  alpha_tilde_thermal_loads: [40.0, 250.0, 500.0, 1000.0]

map:
  strain: {min: 0.001, max: 0.05, n: 50}
  thermal_load: {min: 0.0, max: 1000.0, n: 51}

sensitivity_loads: [[0.005, 40.0], [0.005, 1000.0], [0.05, 40.0], [0.05, 1000.0]]

dem:
  engines: ["lammps", "liggghts"]
  strains: [0.002, 0.005, 0.02, 0.05]
  thermal_loads: [0.0, 40.0, 500.0, 1000.0]
  columns: [1, 1]
  wall: "same"
  conductance: {lammps: "batchelor-obrien", liggghts: "liggghts", yade: "batchelor-obrien"}
  tolerance: 1.0e-6
  max_steps: 0
  batch: 16
  np: 1
  max_memory_mb: 0
  max_time_s: 86400
  validation: {tolerance: 1.0e-4, on_failure: "fail"}

random:
  enabled: true
  sizes: [30]
  seeds: [1, 2, 3, 4, 5]
  polydispersity: 0.1
  size_ratio: null
  jamming: unload
  stresses: [1.0e+6, 1.0e+7, 1.0e+8]
  thermal_loads: [40.0]
  heating_step: 50.0
  hold: search
  contact_mean: force
  tangents: reference
  box_expansion: 0.0
  dem:
    engines: ["lammps", "liggghts"]
    sizes: [30]
    seeds: [1]
    stresses: [1.0e+6]
    thermal_loads: [40.0]
    tolerance: 1.0e-9
    heat_tolerance: null
    stress_rtol: 1.0e-5
    rtol: 1.0e-4
    compare: measurement
    max_steps: 3000000
    heating_step: null
  friction:
    enabled: true
    coefficient: 0.3
    engine: lammps
    path: quasi-static
    sizes: [30]
    seeds: [1]
    stresses: [1.0e+6]
    thermal_load: 1.0
    strain: 1.0e-5
    tolerance: 1.0e-9
    rtol: 1.0e-4
    max_steps: 3000000

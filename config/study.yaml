# The random-bed study of docs/random-packings.md as one run, sized for the SLURM profile:
#   SBATCH_ACCOUNT=A SBATCH_PARTITION=P snakemake --profile profiles/slurm --configfile config/study.yaml
# Keys left out take their schema defaults (config/config.yaml's column, models and lattice
# DEM cases). Each random job asks for 3 x its estimate from the per-state times measured
# on the development machine (analysis.report.random_beds.job_resources; the whole study
# has not been run: its time is that estimate, docs/random-packings.md "The full study").
random:
  sizes: [100, 500, 1000]
  seeds: [1, 2, 3, 4, 5]
  stresses: [1.0e+6, 1.0e+7, 1.0e+8]
  thermal_loads: [40.0, 500.0, 1000.0]
  dem:
    engines: ["lammps", "liggghts"]
    sizes: [500]
    # seeds 2, 3: the network solver reached 5 of their 6 states at 40 K (seed 3 at 1 MPa
    # unjams, as seed 1 does) and both engines reproduced them (bench_dem_states.py)
    seeds: [2, 3]
    stresses: [1.0e+6, 1.0e+7, 1.0e+8]
    thermal_loads: [40.0]
    # at 100 MPa a 1e-6 squeeze moves σ by 5e-5: the default 1e-9 left seed 2's stiffness
    # 1.49e-4 from the network solver's (> rtol), 1e-10 leaves 2.3e-5; LIGGGHTS cannot reach
    # 1e-10 in the heat measures on seed 3 (its heat imbalance stays at 1.44e-10), so they
    # get 1e-9 of their own: both seeds pass in both engines at 3.2e-5 to 3.5e-5 (4.6e-5 to
    # 6.8e-5 with one tolerance of 2e-10; bench_random_states.py --stress 1e8
    # --tolerance 1e-10 --heat-tolerance 1e-9 --heating-step 10)
    tolerance: 1.0e-10
    heat_tolerance: 1.0e-9
    # 10 K heating steps for the DEM states and their network reference: with the 50 K path
    # LAMMPS ended seed 2 at 10 MPa in another heated state (β 5.05 % low, an earlier
    # machine's bed), with 10 K steps both engines within 4.4e-6 (seed 2) and 3.5e-5
    # (seed 3) of the network solver (bench_random_states.py --heating-step 10)
    heating_step: 10.0
    # this machine's seed 2 bed has two steady states within reach of one start at 10 MPa
    # (340 K) and 1 MPa (310 K): both engines take one, the network solver the other
    # (network_deviation 8.2e-4 at 10 MPa), while every engine state is a steady state of
    # the network model to 3.5e-9; so each state is checked, and the forks are reported
    # (docs/assumptions.md RB14; bench_random_states.py 500 2 --stress 1e7 --compare states)
    compare: states
  # the DEM-only friction study on the beds of benchmarks/bench_friction.py (n = 100)
  friction:
    sizes: [100]
    seeds: [1, 2, 3, 4, 5]
    stresses: [1.0e+6, 1.0e+7, 1.0e+8]

"""alphatilde: thermo-mechanics of compacted granular beds.

Particle mechanics (PMA), conventional continuum (CMA), the effective thermal
expansion coefficient α̃ and the Improved-CMA of Küçük, Gonzalez and Cuitiño,
with DEM validation in LAMMPS and LIGGGHTS. SI units throughout.
"""

__version__ = "0.1.0"

"""Engine input templates (Jinja2), one folder per engine dialect.

Installed as ``analysis.lammps_inputs`` and read with ``importlib.resources``, so the
templates ship inside the wheel.
"""

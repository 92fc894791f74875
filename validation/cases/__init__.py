"""Validation cases: one module per case with ``run(preset) -> Dataset`` and
``compare(ds) -> dict`` of named errors; presets ``tiny``, ``compact``, ``full``.

:data:`CASES` is the registry ``grainflow validate`` lists and runs: name -> module.  A case
whose ``run`` accepts the keywords ``checkpoint`` (a path) and ``resume`` (a path or None)
checkpoints its long loops there and resumes from them; ``TOLERANCES`` (name -> limit), when
a module defines it, says which named errors must stay below what.
"""
CASES = {
    "turbulent_channel": "validation.cases.turbulent_channel",
    "lammps_bed": "validation.cases.lammps_bed",
    "sphere_arrays": "validation.cases.sphere_arrays",
    "settling": "validation.cases.settling",
    "rotating_sphere": "validation.cases.rotating_sphere",
    "bouncing": "validation.cases.bouncing",
    "wwf_bedload": "validation.cases.wwf_bedload",
    "creep": "validation.cases.creep",
    "narrow_flume": "validation.cases.narrow_flume",
}

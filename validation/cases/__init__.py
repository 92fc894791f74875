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


def merge_overrides(preset_params: dict, overrides: dict, optional=()) -> dict:
    """``preset_params`` updated with ``overrides``; raises ``ValueError`` naming any key
    that is neither a preset parameter nor in ``optional`` (a typo would otherwise be
    ignored and the run would silently use the preset's value)."""
    allowed = set(preset_params) | set(optional)
    unknown = sorted(set(overrides) - allowed)
    if unknown:
        raise ValueError(f"overrides {unknown!r}: not parameters of the case "
                         f"(allowed: {', '.join(sorted(allowed))})")
    return {**preset_params, **overrides}

"""Studies: reproducible measurements behind statements in the docs that are not (yet) a
validation case with presets (each module runs as ``python -m validation.studies.NAME``)."""

"""Files at the edge. ``io.files``: reading text and TOML with one-line errors naming file and
line, finding presets in the package data (base layer, knows no physics). ``io.importers``:
vehicles from the files of other tools (FASTSim 3 YAML, EPA test-car list), a layer above
physics (see docs/architecture.md). ``io.jsonable``: the JSON-safe form of a result (NaN as
null), for every JSON the package writes.
"""

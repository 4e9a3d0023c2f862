"""The JSON Schema of design.json (formats/design.schema.json), checked by
the reference implementation of JSON Schema (python-jsonschema, draft
2020-12) against every design file the tests wrote.

The schema itself is checked against the draft's metaschema; then every
`design.json` under the given folders (the Rust tests' folders and the
reader scripts' work folders) must validate, and so must heft's own goldens of
version 2. A schema that accepts everything would pass that, so three edited
designs must each be refused: an unknown field, a cell state heft does not
write, a missing mass property.
Closes with "N passed, N failed"; exits 1 on any failure.

Usage: python check_schema.py SCHEMA FOLDER...
"""

import copy
import json
import sys
from pathlib import Path

from jsonschema import Draft202012Validator

from readers_common import check, finish


def main():
    schema_path, folders = Path(sys.argv[1]), [Path(f) for f in sys.argv[2:]]
    schema = json.loads(schema_path.read_text())
    Draft202012Validator.check_schema(schema)
    check("the schema is a valid draft 2020-12 schema", True)
    validator = Draft202012Validator(schema)

    files = sorted({p for f in folders if f.exists() for p in f.rglob("design.json")})
    designs = []
    for p in files:
        d = json.loads(p.read_text())
        if d.get("version") != 2:
            continue
        designs.append(d)
        errors = sorted(validator.iter_errors(d), key=lambda e: list(e.absolute_path))
        check(
            f"{p}",
            not errors,
            "; ".join(f"{'/'.join(map(str, e.absolute_path))}: {e.message[:160]}" for e in errors[:3]),
        )
    check("the tests wrote designs to check", len(designs) >= 20, f"{len(designs)} designs")

    kinds = {d["request"].get("target_source", {}).get("kind", "size") for d in designs}
    check("designs of every target kind were checked", {"size", "template", "model"} <= kinds, f"{sorted(kinds)}")
    if designs:
        base = designs[0]
        edits = [
            ("an unknown top-level field", lambda d: d.update(extra=1)),
            ("a cell state heft does not write", lambda d: d["controller"]["cells"][0].update(state="hollow")),
            ("a missing mass property", lambda d: d["mass_properties"].pop("ix_g_mm2")),
            ("a weight both a ball and a hex nut", lambda d: d["controller"]["weight"].update(
                hex_nut={"across_flats_mm": 10.0, "thickness_mm": 5.2, "hole_mm": 5.35, "mass_g": 2.6})),
            ("a socket of a shape heft does not cut", lambda d: d["cut"]["sockets"].append(
                {"cell": 0, "center_mm": [0.0, 0.0], "diameter_mm": 9.1, "shape": "square"})),
        ]
        nuts = [d for d in designs if "hex_nut" in d["controller"]["weight"]]
        check("designs with hex nuts were checked", nuts, f"{len(nuts)} designs")
        for name, edit in edits:
            d = copy.deepcopy(base)
            edit(d)
            check(f"the schema refuses {name}", not validator.is_valid(d))
    finish("schema")


if __name__ == "__main__":
    main()

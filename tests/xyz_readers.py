"""Reads an extended XYZ file written by `sweep snapshot` with ASE and with OVITO, and prints
what each understood as one JSON object: {"ase": {...}, "ovito": {...}}, each with the particle
count, the cell (3 x 3), pbc, the velocities, the radii and the cluster ids. Used by the export
test in tests/suite/report.rs (the readers come from scripts/install-xyz-readers.sh)."""

import json
import sys

import ase.io
from ovito.io import import_file


def rows(a):
    return [[float(x) for x in r] for r in a]


def main(path):
    atoms = ase.io.read(path)
    by_ase = {
        "count": len(atoms),
        "cell": rows(atoms.cell[:]),
        "pbc": [bool(p) for p in atoms.pbc],
        "velocity": rows(atoms.arrays["velo"]),
        "radius": [float(r) for r in atoms.arrays["radius"]],
        "cluster": [int(c) for c in atoms.arrays["cluster"]],
        "species": sorted(set(atoms.get_chemical_symbols())),
    }
    data = import_file(path).compute()
    p = data.particles
    by_ovito = {
        "count": int(p.count),
        "cell": [[float(data.cell[i, j]) for j in range(3)] for i in range(3)],
        "pbc": [bool(x) for x in data.cell.pbc],
        "velocity": rows(p["Velocity"][...]),
        "radius": [float(r) for r in p["Radius"][...]],
        "cluster": [int(c) for c in p["Cluster"][...]],
    }
    print(json.dumps({"ase": by_ase, "ovito": by_ovito}))


if __name__ == "__main__":
    main(sys.argv[1])

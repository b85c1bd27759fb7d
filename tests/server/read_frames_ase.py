#!/usr/bin/python3
# Reads frames back with ASE (Debian's python3-ase), a reader lfdem did not write, for
# e2e_structure_test.cpp: prints {"frames": [{"positions", "cell", "radius"?}, ...]} as JSON.
#   read_frames_ase.py FILE FORMAT      FORMAT: extxyz | lammps-dump-text
import json
import sys

import ase.io

path, fmt = sys.argv[1], sys.argv[2]
out = []
for atoms in ase.io.read(path, format=fmt, index=":"):
    frame = {"positions": atoms.positions.tolist(), "cell": atoms.cell.array.tolist(),
             "pbc": [bool(p) for p in atoms.get_pbc()]}
    if "radius" in atoms.arrays:
        frame["radius"] = atoms.arrays["radius"].tolist()
    out.append(frame)
json.dump({"frames": out}, sys.stdout)

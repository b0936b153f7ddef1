"""Small helpers shared by the case scripts: CSV writing, timing."""
import os
import numpy as np

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data")
FEM_LINE = ("FEM: scikit-fem, axisymmetric (r,z) Taylor-Hood P2-P1 (u P2, p P1) on "
            "straight-sided gmsh triangles, boundary vertices snapped to the exact curve; "
            "incompressible nu=0.5, mu=E/3, E=1, R=1; linear small strain on the reference geometry")


def write_csv(name, header, cols, rows):
    path = os.path.join(DATA, name)
    os.makedirs(DATA, exist_ok=True)
    with open(path, "w") as f:
        for h in header:
            f.write("# " + h + "\n")
        f.write(",".join(cols) + "\n")
        for r in rows:
            f.write(",".join(x if isinstance(x, str) else "%.8g" % x for x in r) + "\n")
    print("wrote", os.path.normpath(path))

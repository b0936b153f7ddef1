"""Regenerate every FEM reference in validation/data/:  python3 validation/fem/run_all.py

Runs the patch test, the gravity cases and the contact cases, then prints a
summary table.  Arguments (optional) select cases by name, e.g.
`run_all.py sphere_hung dome_paddle`.
"""
import os
import sys
import time
import warnings

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
warnings.filterwarnings("ignore")
import logging                                    # silence skfem's C_CONTIGUOUS notes
logging.disable(logging.WARNING)

import numpy as np
import verify
import gravity
import contact
from axisym import rel


def main(which):
    t0 = time.time()
    verify.main()
    g = gravity.main(which)
    c = contact.main(which)
    print("\n=== summary (finest mesh; rel = relative difference to the second finest) ===")
    for name, r in g.items():
        print("%-18s key u_z = %+.6f  rel %.1e   |reaction|/exact weight = %.6f"
              % (name, r["kz"][-1], rel(r["kz"][-1], r["kz"][-2]), abs(r["react"]) / r["weight"]))
    for name, (out, expo) in c.items():
        for i, d in enumerate(contact.DELTAS):
            f, cc = out[i][-1], out[i][-2]
            extra = ""
            if name == "sphere_plates":
                extra = "  F/F_Hertz = %.4f" % (f["F"] / ((16.0 / 9.0) * (d / 2) ** 1.5))
            print("%-18s delta=%.2f F = %.6f (rel %.1e)  a = %.4f (rel %.1e)  exponent = %s%s"
                  % (name, d, f["F"], rel(f["F"], cc["F"]), f["a"], rel(f["a"], cc["a"]),
                     "%.4f" % expo[i - 1] if i else "  -   ", extra))
    if "sphere_plates" in c:
        F = np.array([lv[-1]["F"] for lv in c["sphere_plates"][0]])
        print("sphere_plates F/F_Hertz extrapolated (linear in sqrt(delta)) to delta -> 0: %.4f"
              % contact._extrap(F, lambda d: (16.0 / 9.0) * (d / 2) ** 1.5))
    print("total time %.0f s" % (time.time() - t0))


if __name__ == "__main__":
    main(sys.argv[1:] or None)

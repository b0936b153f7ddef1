"""Optional 3D cross-check of sphere_hung: tetrahedral Taylor-Hood P2-P1.

Unit sphere (OCC, split at z = 0.8), u = 0 on the surface cap z >= 0.8, gravity -z.
Compares the bottom-pole u_z with the axisymmetric result.  python3 check3d.py [h ...]
"""
import sys
import time
import numpy as np
import scipy.sparse as sp
from skfem import MeshTet, Basis, ElementVector, ElementTetP2, ElementTetP1, \
    BilinearForm, LinearForm, asm
from skfem.helpers import ddot, sym_grad, div
from axisym import _linsolve


def sphere_mesh(h, rim=3.0):
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    s = gmsh.model.occ.addSphere(0, 0, 0, 1)
    b = gmsh.model.occ.addBox(-2, -2, 0.8, 4, 4, 2)
    out, _ = gmsh.model.occ.fragment([(3, s)], [(3, b)])
    gmsh.model.occ.synchronize()
    for dim, tag in out:
        com = gmsh.model.occ.getCenterOfMass(dim, tag)
        if np.linalg.norm(com) > 1:                 # the box outside the sphere
            gmsh.model.occ.remove([(dim, tag)], recursive=True)
    gmsh.model.occ.removeAllDuplicates()
    gmsh.model.occ.synchronize()
    # refine to h/rim near the cap edge (circle z = 0.8), where the stress is singular
    edge = [t for d, t in gmsh.model.getEntities(1)
            if abs(gmsh.model.occ.getCenterOfMass(1, t)[2] - 0.8) < 1e-6]
    fd = gmsh.model.mesh.field.add("Distance")
    gmsh.model.mesh.field.setNumbers(fd, "CurvesList", edge)
    gmsh.model.mesh.field.setNumber(fd, "Sampling", 200)
    ft = gmsh.model.mesh.field.add("Threshold")
    gmsh.model.mesh.field.setNumber(ft, "InField", fd)
    gmsh.model.mesh.field.setNumber(ft, "SizeMin", h / rim)
    gmsh.model.mesh.field.setNumber(ft, "SizeMax", h)
    gmsh.model.mesh.field.setNumber(ft, "DistMin", 0.0)
    gmsh.model.mesh.field.setNumber(ft, "DistMax", 0.3)
    gmsh.model.mesh.field.setAsBackgroundMesh(ft)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.model.mesh.generate(3)
    ntag, xyz, _ = gmsh.model.mesh.getNodes()
    et, _, en = gmsh.model.mesh.getElements(3)
    gmsh.finalize()
    tet = np.asarray(en[list(et).index(4)], int).reshape(-1, 4)
    used = np.unique(tet)
    lut = np.full(ntag.max() + 1, -1)
    lut[ntag] = np.arange(len(ntag))
    pos = np.full(ntag.max() + 1, -1)
    pos[used] = np.arange(len(used))
    p = xyz.reshape(-1, 3)[lut[used]].T
    return MeshTet(np.ascontiguousarray(p), np.ascontiguousarray(pos[tet].T))


def solve(h):
    m = sphere_mesh(h)
    ub = Basis(m, ElementVector(ElementTetP2()), intorder=4)
    pb = Basis(m, ElementTetP1(), intorder=4)
    mu = 1.0 / 3.0
    A = asm(BilinearForm(lambda u, v, w: 2 * mu * ddot(sym_grad(u), sym_grad(v))), ub)
    B = asm(BilinearForm(lambda u, q, w: -q * div(u)), ub, pb)
    K = sp.bmat([[A, B.T], [B, None]], format="csr")
    F = np.r_[asm(LinearForm(lambda v, w: -v.value[2]), ub), np.zeros(pb.N)]
    cap = m.facets_satisfying(lambda x: x[2] > 0.8 - 1e-9, boundaries_only=True)
    D = ub.get_dofs(cap).flatten()
    free = np.setdiff1d(np.arange(K.shape[0]), D)
    x = np.zeros(K.shape[0])
    x[free] = _linsolve(K[free][:, free], F[free])
    R = K @ x - F
    iz = ub.split_indices()[2]
    react = R[np.intersect1d(D, iz)].sum()
    k = np.argmin(np.linalg.norm(m.p - np.array([[0], [0], [-1.0]]), axis=0))
    pb2 = ub.split_bases()[2]
    uz = (pb2.probes(m.p[:, [k]] * (1 - 1e-9)) @ x[:ub.N][iz])[0]
    return m, uz, react, m.p[:, k], K.shape[0]


def main(hs=(0.2, 0.14, 0.1, 0.07)):
    from common import write_csv
    rows = []
    for h in hs:
        t = time.time()
        m, uz, react, pk, n = solve(h)
        rows.append((h, m.t.shape[1], n, uz, react, uz * (4 * np.pi / 3) / react))
        print("3D h=%.3f tets=%d dofs=%d  bottom point %s  u_z=%.6f  cap reaction=%.6f  "
              "u_z scaled to the exact weight=%.6f  (%.0fs)"
              % (h, m.t.shape[1], n, np.round(pk, 4), uz, react, rows[-1][-1], time.time() - t),
              flush=True)
    hdr = ["case: sphere_hung 3D cross-check (not needed for the references): unit sphere, u=0 on the "
           "surface cap z>=0.8, gravity -z, rho g = E = 1, nu=0.5",
           "FEM: scikit-fem, tetrahedral Taylor-Hood P2-P1 on straight-sided gmsh (OCC) tets, size h, refined to h/3 at the cap edge circle z=0.8",
           "uz_scaled = u_z * (4 pi/3) / reaction: removes the polygonal volume deficit (load is linear)",
           "compare with the axisymmetric bottom-pole u_z in sphere_hung.csv"]
    if len(rows) >= 3:                     # Richardson from the last three (h ratios ~ equal)
        (h1, y1), (h2, y2), (h3, y3) = [(r[0], r[-1]) for r in rows[-3:]]
        q = (y2 - y1) / (y3 - y2)
        order = np.log(q) / np.log(h2 / h3)
        ext = y3 + (y3 - y2) / (q - 1)
        hdr.append("Richardson from the three finest (u_z_scaled): observed order %.2f, "
                   "extrapolated u_z = %.5f" % (order, ext))
        print(hdr[-1])
    write_csv("sphere_hung_3d.csv", hdr, ["h", "tets", "dofs", "u_z_bottom", "cap_reaction",
                                          "u_z_scaled"], rows)


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]] or (0.2, 0.14, 0.1, 0.07))

"""Axisymmetric incompressible linear elasticity, Taylor-Hood P2-P1 (scikit-fem).

Coordinates x[0] = r >= 0, x[1] = z.  Unknowns u = (u_r, u_z) (P2), p (P1).
Weak form per radian (all integrals carry the weight r dr dz):

    int 2 mu eps(u):eps(v) r  -  int p div(v) r  =  int f.v r
                                 int q div(u) r  =  0

with eps_rr = du_r/dr, eps_zz = du_z/dz, eps_rz = (du_r/dz + du_z/dr)/2,
eps_tt = u_r/r and div u = du_r/dr + u_r/r + du_z/dz.  u_r = 0 on the axis.
Forces reported are total (multiplied by 2 pi).
Contact with a rigid frictionless plane z = zp (normal -z, or +z) is handled by
a primal-dual active set on the u_z dofs of the curved surface.
"""
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu
import skfem
from skfem import MeshTri, Basis, ElementVector, ElementTriP2, ElementTriP1, \
    BilinearForm, LinearForm, asm

TWO_PI = 2.0 * np.pi


def _linsolve(K, rhs):
    """Sparse direct solve: MKL Pardiso if installed (5x faster), else SuperLU."""
    try:
        import pypardiso
        return pypardiso.spsolve(K.tocsr(), rhs)
    except ImportError:
        return splu(K.tocsc()).solve(rhs)
INTORDER = 6


# ----------------------------------------------------------------- meshing --
def gmsh_mesh(loop, hmax, refine=(), snap=None):
    """Triangulate the closed polygon/spline loop in the (r, z) plane.

    loop   : list of segments, each an (n, 2) array of points; segment k ends
             where k+1 starts; 2 points -> straight line, more -> spline.
    refine : list of (r, z, hmin, dmin, slope): size hmin within distance
             dmin of (r, z), then growing with the given slope up to hmax.
    snap   : optional function (r, z) -> (r, z) that moves a boundary vertex
             onto the exact curve (applied to vertices off the axis/flat parts).
    """
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.Algorithm", 6)
    gmsh.option.setNumber("Mesh.MeshSizeMax", hmax)
    gmsh.model.add("m")
    geo = gmsh.model.geo
    first = None
    prev = None
    curves = []
    for k, seg in enumerate(loop):
        seg = np.asarray(seg, float)
        tags = []
        for j, (r, z) in enumerate(seg):
            if j == 0 and prev is not None:
                tags.append(prev)
            elif j == len(seg) - 1 and k == len(loop) - 1:
                tags.append(first)
            else:
                tags.append(geo.addPoint(r, z, 0.0))
            if first is None:
                first = tags[0]
        prev = tags[-1]
        curves.append(geo.addLine(*tags) if len(tags) == 2 else geo.addSpline(tags))
    cl = geo.addCurveLoop(curves)
    geo.addPlaneSurface([cl])
    geo.synchronize()
    fields = []
    for (r, z, hmin, dmin, slope) in refine:
        pt = gmsh.model.geo.addPoint(r, z, 0.0)
        gmsh.model.geo.synchronize()
        fd = gmsh.model.mesh.field.add("Distance")
        gmsh.model.mesh.field.setNumbers(fd, "PointsList", [pt])
        ft = gmsh.model.mesh.field.add("Threshold")
        gmsh.model.mesh.field.setNumber(ft, "InField", fd)
        gmsh.model.mesh.field.setNumber(ft, "SizeMin", hmin)
        gmsh.model.mesh.field.setNumber(ft, "SizeMax", hmax)
        gmsh.model.mesh.field.setNumber(ft, "DistMin", dmin)
        gmsh.model.mesh.field.setNumber(ft, "DistMax", dmin + (hmax - hmin) / slope)
        fields.append(ft)
    fc = gmsh.model.mesh.field.add("Constant")
    gmsh.model.mesh.field.setNumber(fc, "VIn", hmax)
    fields.append(fc)
    fm = gmsh.model.mesh.field.add("Min")
    gmsh.model.mesh.field.setNumbers(fm, "FieldsList", fields)
    gmsh.model.mesh.field.setAsBackgroundMesh(fm)
    gmsh.model.mesh.generate(2)
    ntag, xyz, _ = gmsh.model.mesh.getNodes()
    etypes, _, enodes = gmsh.model.mesh.getElements(2)
    gmsh.finalize()
    tri = np.asarray(enodes[list(etypes).index(2)], int).reshape(-1, 3)
    pos = np.full(ntag.max() + 1, -1)
    used = np.unique(tri)
    pos[used] = np.arange(len(used))
    lut = {t: i for i, t in enumerate(ntag)}
    P = np.array([xyz.reshape(-1, 3)[lut[t], :2] for t in used]).T
    P[0, np.abs(P[0]) < 1e-13] = 0.0
    m = MeshTri(np.ascontiguousarray(P), np.ascontiguousarray(pos[tri].T))
    if snap is not None:
        bv = np.unique(m.facets[:, m.boundary_facets()])
        for i in bv:
            r, z = m.p[:, i]
            if r > 1e-12 and abs(z) > 1e-12:
                m.p[:, i] = snap(r, z)
    return m


def ellipse_pts(a, c, t0, t1, n=400):
    """Points (a sin t, c cos t) for t from t0 to t1 (t = polar parameter from +z)."""
    t = np.linspace(t0, t1, n)
    return np.c_[a * np.sin(t), c * np.cos(t)]


def snap_ellipse(a, c):
    def f(r, z):
        s = np.hypot(r / a, z / c)
        return r / s, z / s
    return f


# ------------------------------------------------------------------ forms --
@BilinearForm
def _a(u, v, w):
    r = w.x[0]
    du, dv = u.grad, v.grad
    err, ezz, erz, ett = du[0][0], du[1][1], 0.5 * (du[0][1] + du[1][0]), u.value[0] / r
    frr, fzz, frz, ftt = dv[0][0], dv[1][1], 0.5 * (dv[0][1] + dv[1][0]), v.value[0] / r
    return 2.0 * w.mu * (err * frr + ezz * fzz + 2.0 * erz * frz + ett * ftt) * r


@BilinearForm
def _b(u, q, w):
    r = w.x[0]
    return -q * (r * (u.grad[0][0] + u.grad[1][1]) + u.value[0])


@LinearForm
def _f(v, w):
    return (w.fr * v.value[0] + w.fz * v.value[1]) * w.x[0]


class Problem:
    """One mesh: assembled saddle matrix, dof bookkeeping, solves."""

    def __init__(self, mesh, E=1.0):
        self.m = mesh
        self.mu = E / 3.0
        self.ub = Basis(mesh, ElementVector(ElementTriP2()), intorder=INTORDER)
        self.pb = Basis(mesh, ElementTriP1(), intorder=INTORDER)
        self.nu = self.ub.N
        A = asm(_a, self.ub, mu=self.mu)
        B = asm(_b, self.ub, self.pb)
        self.K = sp.bmat([[A, B.T], [B, None]], format="csr")
        self.ir, self.iz = self.ub.split_indices()
        self.sb = self.ub.split_bases()[0]        # scalar P2 basis
        self.F = np.zeros(self.K.shape[0])
        self.bfacets = mesh.boundary_facets()

    # --- dof selection on boundary facets chosen by a test on facet midpoints
    def facets(self, test):
        mid = self.m.p[:, self.m.facets[:, self.bfacets]].mean(axis=1)
        return self.bfacets[test(mid[0], mid[1])]

    def dofs(self, facets, comp):
        d = self.ub.get_dofs(facets).flatten()
        return np.intersect1d(d, self.ir if comp == 0 else self.iz)

    def axis_dofs(self):
        return self.dofs(self.facets(lambda r, z: r < 1e-12), 0)

    def gravity(self, gr, gz):
        self.F = np.zeros(self.K.shape[0])
        self.F[:self.nu] = asm(_f, self.ub, fr=gr, fz=gz)

    def solve(self, D, g):
        """Dirichlet dofs D with values g; returns (u, p, reaction at D per radian)."""
        n = self.K.shape[0]
        x = np.zeros(n)
        x[D] = g
        free = np.setdiff1d(np.arange(n), D)
        rhs = self.F[free] - self.K[free][:, D] @ g
        x[free] = _linsolve(self.K[free][:, free], rhs)
        R = self.K @ x - self.F
        return x[:self.nu], x[self.nu:], R[D]

    # --- post-processing
    def values(self, u, pts):
        """u_r, u_z at points pts (2, n) of the exact boundary curve: each point is
        moved to the nearest point of the polygonal mesh boundary (a distance
        <= h^2/8R), then 1e-9 into the adjacent triangle."""
        m = self.m
        fa = self.bfacets
        A, B = m.p[:, m.facets[0, fa]], m.p[:, m.facets[1, fa]]
        cen = m.p[:, m.t[:, m.f2t[0, fa]]].mean(axis=1)
        q = []
        for x in np.asarray(pts, float).T:
            d = B - A
            s = np.clip(np.sum((x[:, None] - A) * d, 0) / np.sum(d * d, 0), 0, 1)
            y = A + s * d
            k = np.argmin(np.sum((y - x[:, None]) ** 2, 0))
            q.append(y[:, k] + 1e-9 * (cen[:, k] - y[:, k]))
        P = self.sb.probes(np.array(q).T)
        return P @ u[self.ir], P @ u[self.iz]

    def volume(self):
        return TWO_PI * asm(LinearForm(lambda v, w: v * w.x[0]), self.pb).sum()

    def div_check(self, u):
        """(2 pi int div u r, ||div u||_L2 / ||grad u||_L2)."""
        ui = self.ub.interpolate(u)
        x = self.ub.global_coordinates().value
        r = x[0]
        g = ui.grad
        div = g[0][0] + g[1][1] + ui.value[0] / r
        dx = self.ub.dx
        tot = TWO_PI * np.sum(div * r * dx)
        n2 = np.sum(div ** 2 * r * dx)
        g2 = np.sum((g[0][0] ** 2 + g[1][1] ** 2 + g[0][1] ** 2 + g[1][0] ** 2
                     + (ui.value[0] / r) ** 2) * r * dx)
        return tot, np.sqrt(n2 / g2)

    def contact(self, D0, g0, cand, zplate, sign=-1, maxit=50, active=None):
        """Rigid frictionless plane z = zplate; sign=-1: plate above (body below it).

        D0, g0 : other Dirichlet dofs/values; cand: candidate u_z dofs.
        Returns dict with u, p, active dofs, force (total, >0 = compressive),
        iterations.
        """
        z0 = self.ub.doflocs[1, cand]
        over = lambda zz: (zz - zplate) * (-sign)   # > 0 means penetration
        act = over(z0) > 0 if active is None else active.copy()
        hist = []
        for it in range(1, maxit + 1):
            D = np.r_[D0, cand[act]]
            g = np.r_[g0, zplate - z0[act]]
            u, p, R = self.solve(D, g)
            lam = np.zeros(len(cand))
            lam[act] = R[len(D0):]          # force on body at contact dofs
            gap_pen = over(z0 + u[cand])
            tensile = act & (lam * (-sign) > 0)   # plate would have to pull
            new = (act & ~tensile) | (~act & (gap_pen > 1e-12))
            hist.append(int(act.sum()))
            if np.array_equal(new, act):
                break
            act = new
        F = TWO_PI * np.sum(lam[act]) * sign
        return dict(u=u, p=p, R=R, active=act, lam=lam, force=F, it=it, hist=hist)


def rel(a, b):
    return abs(a - b) / max(abs(a), abs(b), 1e-300)

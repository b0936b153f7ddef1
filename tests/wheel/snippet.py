# The stand-in for README.md's Python snippet (tests/wheel/run.sh runs it from the installed wheel).
import fiberfluid as ff
mesh = ff.Mesh.icosphere(2, 1.0)
body = ff.Body(mesh, young=3.0, surface_tension=3.0, density=1.0)
body.fix(mesh.positions[:, 2] >= 0.8)
body.set_acceleration([0, 0, -10])
body.step(10)
print(body.pressure, body.volume)

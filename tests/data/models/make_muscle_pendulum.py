"""Generate tests/data/models/muscle_pendulum.osim with the OpenSim 4.6 API (run: python
tests/data/models/make_muscle_pendulum.py). A 1 kg, 0.5 m rod hinged at the ground origin
(PinJoint about z), moved by two DeGrooteFregly2016Muscles with two-point paths, `flexor`
(ground (0.06, 0.05, 0) m to rod (0.02, -0.2, 0) m) and `extensor` (mirrored in x). Small and
fast: used by the muscle-driven optimal-control tests."""
from pathlib import Path

import opensim as osim

model = osim.Model()
model.setName("muscle_pendulum")
rod = osim.Body("rod", 1.0, osim.Vec3(0, -0.25, 0), osim.Inertia(0.0208, 0.0005, 0.0208))
model.addBody(rod)
pin = osim.PinJoint("hinge", model.getGround(), osim.Vec3(0), osim.Vec3(0), rod, osim.Vec3(0), osim.Vec3(0))
c = pin.updCoordinate()
c.setName("theta")
c.setRangeMin(-1.5)
c.setRangeMax(1.5)
model.addJoint(pin)
for name, side in (("flexor", 1.0), ("extensor", -1.0)):
    m = osim.DeGrooteFregly2016Muscle()
    m.setName(name)
    m.set_max_isometric_force(400.0)
    m.set_optimal_fiber_length(0.10)
    m.set_tendon_slack_length(0.12)
    m.set_pennation_angle_at_optimal(0.1)
    m.set_max_contraction_velocity(10.0)
    m.addNewPathPoint(f"{name}_origin", model.getGround(), osim.Vec3(side * 0.06, 0.05, 0))
    m.addNewPathPoint(f"{name}_insertion", rod, osim.Vec3(side * 0.02, -0.2, 0))
    model.addForce(m)
model.finalizeConnections()
model.printToXML(str(Path(__file__).with_name("muscle_pendulum.osim")))

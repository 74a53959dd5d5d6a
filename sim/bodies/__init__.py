"""Levels 3 and 4 of the thesis: MuJoCo bodies (CGS: cm, g, s), built in code with MjSpec.

:mod:`~sim.bodies.locust` (the locust femur-tibia hinge of section 4.6 driven by its extensor
MTU and the spiking activation model), :mod:`~sim.bodies.beetle_body` (the dung beetle of
Table 4.2: 6 legs x 3 joints), :mod:`~sim.bodies.terrain` (uneven ground of section 7.2.3),
:mod:`~sim.bodies.controllers` (tripod gait targets and the PD muscle controller),
:mod:`~sim.bodies.beetle` (whole-body runs), :mod:`~sim.bodies.fixed_body` (the fixed-body
activation optimiser of section 7.2.2) and :mod:`~sim.bodies.replay` (poses for viewers).
Body, terrain and controller are kept apart.
"""

from sim.bodies import beetle, beetle_body, controllers, fixed_body, locust, replay, terrain
from sim.bodies.beetle_body import BeetleParams
from sim.bodies.controllers import PDMuscleController, TripodGait
from sim.bodies.locust import LocustFeTi, PhysicsJointOptions
from sim.bodies.terrain import UnevenBoxes

__all__ = ["beetle", "beetle_body", "controllers", "fixed_body", "locust", "replay", "terrain",
           "BeetleParams", "PDMuscleController", "TripodGait", "LocustFeTi", "PhysicsJointOptions",
           "UnevenBoxes"]

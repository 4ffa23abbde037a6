"""Plant simulator of the HIL harness: structures, ultrasonic sensors, actuators, the robot's state
and the invariants checked at every tick (SI units throughout: metres, seconds, radians; simulated
time is kept as integer microseconds so runs reproduce bit for bit).

* :mod:`hil.plant.structures` — what the robot climbs: a centre line ``c(s)`` with a radius
  ``r(s)`` (straight and tilted tubes, bends, S-bend, helix, palm trunk) and the geometric queries.
* :mod:`hil.plant.sensors` — the ultrasonic rangers (beam cone or beam axis), their schedule.
* :mod:`hil.plant.actuators` — legs (rate-limited, quantised feedback) and spring-applied clamps.
* :mod:`hil.plant.kinematics` — fast single-pose forward kinematics for the per-tick placement.
* :mod:`hil.plant.plant` — :class:`Plant`: the whole robot on its structure, stepped by the runner.
* :mod:`hil.plant.invariants` — the per-tick safety invariants and the true centring error.
"""

from ringclimb.hil.plant.actuators import Clamp, ClampConfig, LegActuators, LegConfig
from ringclimb.hil.plant.invariants import InvariantMonitor, TickState, Violation, check_tick
from ringclimb.hil.plant.plant import (
    Plant,
    PlantConfig,
    PlantInputs,
    PlantOutputs,
    PlantTruth,
    SensorEvent,
    StartPose,
)
from ringclimb.hil.plant.sensors import SensorConfig, SensorSchedule, UltrasonicModel
from ringclimb.hil.plant.structures import (
    STRUCTURE_KINDS,
    Bend,
    Helix,
    LocalTube,
    PalmTrunk,
    SBend,
    StraightTube,
    Structure,
    TiltedTube,
)

__all__ = [
    "STRUCTURE_KINDS",
    "Bend",
    "Clamp",
    "ClampConfig",
    "Helix",
    "InvariantMonitor",
    "LegActuators",
    "LegConfig",
    "LocalTube",
    "PalmTrunk",
    "Plant",
    "PlantConfig",
    "PlantInputs",
    "PlantOutputs",
    "PlantTruth",
    "SBend",
    "SensorConfig",
    "SensorEvent",
    "SensorSchedule",
    "StartPose",
    "StraightTube",
    "Structure",
    "TickState",
    "TiltedTube",
    "UltrasonicModel",
    "Violation",
    "check_tick",
]

"""The thesis's two-link flexible-joint arm: model, computed-torque control, simulator and plant."""

from flexshape.plants.arm.calibrate import Calibration, calibrate_dissipation
from flexshape.plants.arm.model import RobotParameters, default_robot, load_robot
from flexshape.plants.arm.plant import ArmPlant

__all__ = ["ArmPlant", "Calibration", "calibrate_dissipation", "RobotParameters", "load_robot", "default_robot"]

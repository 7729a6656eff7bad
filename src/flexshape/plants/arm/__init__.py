"""The thesis's two-link flexible-joint arm: model, computed-torque control, simulator and plant."""

from typing import TYPE_CHECKING

from flexshape._lazy import lazy_face

# Lazy (PEP 562): the plant and its modes load without the simulator's numba kernels.
__getattr__, __dir__ = lazy_face(
    __name__,
    [
        ("flexshape.plants.arm.plant", ("ArmPlant",)),
        ("flexshape.plants.arm.calibrate", ("Calibration", "calibrate_dissipation")),
        ("flexshape.plants.arm.model", ("RobotParameters", "load_robot", "default_robot")),
    ],
    submodules={
        name: f"{__name__}.{name}"
        for name in (
            "batch",
            "calibrate",
            "control",
            "friction",
            "gains",
            "kinematics",
            "log",
            "model",
            "modes",
            "plant",
            "simulator",
            "stability",
        )
    },
)

if TYPE_CHECKING:  # the eager face, for type checkers
    from flexshape.plants.arm.calibrate import Calibration, calibrate_dissipation  # noqa: F401
    from flexshape.plants.arm.model import RobotParameters, default_robot, load_robot  # noqa: F401
    from flexshape.plants.arm.plant import ArmPlant  # noqa: F401

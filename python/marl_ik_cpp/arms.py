"""URDF arms of the example-robot-data package (``pip install 'marl_ik_cpp[robots]'``).

example-robot-data (PyPI, BSD-3-Clause, from Gepetto/LAAS) ships the URDFs of well-known arms. This
module finds them in the installed package and loads the chain that IK is asked of as a KDL chain
(``Robot.from_urdf``): 7 joints of the Franka Panda, 6 of the UR5. Meshes are referenced by the
files but not needed: KDL reads the joints only.

>>> from marl_ik_cpp.arms import example_robot
>>> panda = example_robot("panda")          # panda_link0 -> panda_hand_tcp
>>> panda.n_joints, panda.has_orientation
(7, True)
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from ._core import Robot

__all__ = ["EXAMPLE_ROBOTS", "ExampleRobot", "example_robot", "example_robot_urdf"]

DISTRIBUTION = "example-robot-data"
EXTRA = "pip install 'marl_ik_cpp[robots]'"


@dataclass(frozen=True)
class ExampleRobot:
    """One arm of example-robot-data: its URDF below the package's ``robots/`` folder and its chain."""

    urdf: str       # e.g. "panda_description/urdf/panda.urdf"
    base_link: str
    tip_link: str
    about: str


EXAMPLE_ROBOTS: dict[str, ExampleRobot] = {
    "panda": ExampleRobot("panda_description/urdf/panda.urdf", "panda_link0", "panda_hand_tcp",
                          "Franka Emika Panda, 7 revolute joints, tip the hand's tool centre point "
                          "(0.1034 m beyond panda_hand, between the fingers; its z axis points out of the hand)"),
    "ur5": ExampleRobot("ur_description/urdf/ur5_robot.urdf", "base_link", "tool0",
                        "Universal Robots UR5, 6 revolute joints in [-2 pi, 2 pi] (elbow [-pi, pi]), tip the "
                        "ROS-Industrial tool flange frame tool0 (z out of the flange)"),
}


def _names() -> str:
    return ", ".join(repr(n) for n in EXAMPLE_ROBOTS)


def example_robot_urdf(name: str) -> Path:
    """The path of the URDF of arm `name` ('panda' or 'ur5') in the installed example-robot-data.

    Raises ValueError for another name, ImportError (naming the extra) when the package is not
    installed, FileNotFoundError when the installed version does not ship the file.
    """
    if name not in EXAMPLE_ROBOTS:
        raise ValueError(f"name must be one of {_names()}, got {name!r}")
    try:
        dist = metadata.distribution(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        raise ImportError(f"example_robot({name!r}) needs the package {DISTRIBUTION}, which is not installed: "
                          f"{EXTRA}") from None
    wanted = "robots/" + EXAMPLE_ROBOTS[name].urdf
    for file in dist.files or []:
        if file.as_posix().endswith(wanted):
            path = Path(str(dist.locate_file(file)))
            if path.is_file():
                return path
    raise FileNotFoundError(f"{DISTRIBUTION} {dist.version} has no file .../{wanted} (needed by "
                            f"example_robot({name!r})); {EXTRA} installs a version that has it")


def example_robot(name: str) -> Robot:
    """Arm `name` of example-robot-data as a KDL chain: 'panda' (panda_link0 -> panda_hand_tcp, 7 joints)
    or 'ur5' (base_link -> tool0, 6 joints). Limits from the URDF; rest 0 where the limits allow it,
    else mid-range. Errors as example_robot_urdf."""
    path = example_robot_urdf(name)  # refuses other names first
    arm = EXAMPLE_ROBOTS[name]
    return Robot.from_urdf(path, base_link=arm.base_link, tip_link=arm.tip_link)

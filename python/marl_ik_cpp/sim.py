"""A rigid arm simulated by MuJoCo (gravity, finite servo gains), to drive through Robot.from_function.

Needs the ``sim`` extra: ``pip install 'marl_ik_cpp[sim]'`` (PyPI ``mujoco``).

:class:`MujocoArm` is a 6-joint arm in a UR5e-like geometry and mass distribution
(shoulder pan, shoulder lift, elbow, three wrist joints; 0.425 m and 0.392 m links,
17 kg of links), written in MJCF by :func:`arm_xml`, with a payload of ``payload`` kg at
the end of a ``tool_length`` tool. Each joint is driven by a MuJoCo position
actuator (a servo: torque kp (target - angle), clamped to a torque limit) with
joint damping and rotor inertia (armature), under gravity. A servo of finite gain
holds the arm only where its error balances gravity, so the arm settles below
where its joint targets point: the settled tip differs from the kinematic FK of the
same targets by the servo sag (millimetres to centimetres, docs/arms.md).

:meth:`MujocoArm.fk` sets the servo targets to q, integrates the arm until it has
settled (all joint speeds and their change over a check below ``settle_tol``) and
returns the tip: the solver only ever sees that settled tip, as on a real arm.
:meth:`MujocoArm.kinematic_fk` is the tip of the same model placed at q, without
physics: what a model-based IK on the arm's kinematic model believes.

Each ``fk`` call starts from rest at the commanded angles (qpos = q, qvel = 0) and
sags from there (``keep_state=False``, the default): the result is a function of q
alone, bit for bit the same for the same q whatever was called before, so solves are
repeatable for a seed. Without friction the servo's equilibrium is the same from
any start, so an arm that moves there from its last pose (``keep_state=True``, as a
real arm does) settles at the same tip to within the settle tolerance (measured:
docs/arms.md), only with more steps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._core import Robot

__all__ = ["JOINTS", "MujocoArm", "MujocoArmParams", "arm_xml", "mujoco_available"]

#: The arm's joints, base to tip.
JOINTS = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")

# Per joint: limits [rad]; the body's offset from its parent [m] and orientation (MJCF quat);
# joint axis in the body; inertial: mass [kg], centre of mass [m], principal inertia [kg m^2].
# A UR5e-like chain (the MuJoCo Menagerie's ur5e layout, rounded).
_CHAIN = (
    ((-np.pi, np.pi), (0.0, 0.0, 0.163), "1 0 0 0", "0 0 1",
     3.7, (0.0, 0.0, 0.0), (0.0103, 0.0103, 0.0067)),
    ((-np.pi, 0.0), (0.0, 0.138, 0.0), "1 0 1 0", "0 1 0",
     8.393, (0.0, 0.0, 0.2125), (0.1339, 0.1339, 0.0151)),
    ((-np.pi, np.pi), (0.0, -0.131, 0.425), "1 0 0 0", "0 1 0",
     2.275, (0.0, 0.0, 0.196), (0.0312, 0.0312, 0.0041)),
    ((-np.pi, np.pi), (0.0, 0.0, 0.392), "1 0 1 0", "0 1 0",
     1.219, (0.0, 0.127, 0.0), (0.0026, 0.0026, 0.0022)),
    ((-np.pi, np.pi), (0.0, 0.127, 0.0), "1 0 0 0", "0 0 1",
     1.219, (0.0, 0.0, 0.1), (0.0026, 0.0026, 0.0022)),
    ((-np.pi, np.pi), (0.0, 0.0, 0.1), "1 0 0 0", "0 1 0",
     0.189, (0.0, 0.077, 0.0), (0.0001, 0.0001, 0.00013)),
)
#: Distance [m] from wrist_3's origin to the flange along its axis.
_FLANGE = 0.1
#: The rest pose [rad]: upper arm up, forearm forward, the tool pointing down.
REST = (0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0)


def _reach_bound(tool_length: float) -> float:
    """A proven bound [m] on |tip - shoulder|. shoulder_lift, elbow and wrist_1 turn about parallel
    axes (their bodies' y), which no joint between them tilts: the offsets from the shoulder to
    wrist_2 keep their y parts (summed) along that axis, and their x-z parts lie in the plane normal
    to it (at most the sum of their lengths). wrist_2 to the tip is one rigid offset (wrist_3's body
    is not rotated and the tip is on its axis). Sampling 200,000 poses finds 1.0513 m of 1.0515 m."""
    offsets = np.array([c[1] for c in _CHAIN[1:5]])
    along, across = abs(offsets[:, 1].sum()), np.hypot(offsets[:, 0], offsets[:, 2]).sum()
    return float(np.hypot(along, across) + np.linalg.norm(np.add(_CHAIN[5][1], (0.0, _FLANGE + tool_length, 0.0))))


def mujoco_available() -> bool:
    """True if MuJoCo can be imported (the ``sim`` extra is installed)."""
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return False
    return True


@dataclass
class MujocoArmParams:
    """The arm's servos, payload and simulation. Units are SI, angles in radians."""

    kp_shoulder: float = 2000.0    #: [N m / rad] servo gain of shoulder pan, shoulder lift and elbow
    kp_wrist: float = 500.0        #: [N m / rad] servo gain of the three wrist joints
    damping_shoulder: float = 120.0  #: [N m s / rad] joint damping of the three large joints
    damping_wrist: float = 15.0    #: [N m s / rad] joint damping of the wrist joints
    armature: float = 0.1          #: [kg m^2] rotor inertia reflected at each joint
    torque_shoulder: float = 150.0  #: [N m] torque limit of the large joints' servos
    torque_wrist: float = 28.0     #: [N m] torque limit of the wrist servos
    payload: float = 1.0           #: [kg] point mass at the tool's end (0: none)
    tool_length: float = 0.1       #: [m] tool from the flange along the last joint's axis; the tip is its end
    gravity: float = 9.81          #: [m/s^2] along -z
    timestep: float = 0.01         #: [s] MuJoCo time step (implicitfast integrator)
    settle_tol: float = 1e-5       #: [rad/s] settled: every joint speed and its change over a check below this
    check_every: int = 10          #: steps between settle checks
    max_steps: int = 20_000        #: steps per fk call at most (RuntimeError beyond)
    keep_state: bool = False       #: True: each call starts where the last one settled (see the module doc)

    def validate(self) -> None:
        """Raises ValueError naming the first field out of range."""
        for name in ("kp_shoulder", "kp_wrist", "damping_shoulder", "damping_wrist", "torque_shoulder",
                     "torque_wrist", "timestep", "settle_tol"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {v}")
        for name in ("armature", "payload", "tool_length", "gravity"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be finite and >= 0, got {v}")
        if self.check_every < 1 or self.max_steps < self.check_every:
            raise ValueError(f"need 1 <= check_every <= max_steps, got {self.check_every} and {self.max_steps}")


def _vec(v) -> str:
    return " ".join(f"{x:.12g}" for x in v)


def arm_xml(params: MujocoArmParams) -> str:
    """The arm's MJCF text for these parameters (no contacts: the links only have inertia)."""
    p = params
    body_open, body_close = [], []
    for k, (name, (lo, hi), pos, quat, axis, mass, com, inertia) in enumerate(
            (JOINTS[i], *_CHAIN[i]) for i in range(len(JOINTS))):
        large = k < 3
        indent = "  " * (k + 2)
        body_open.append(
            f'{indent}<body name="{name}_link" pos="{_vec(pos)}" quat="{quat}">\n'
            f'{indent}  <joint name="{name}" axis="{axis}" range="{lo:.12g} {hi:.12g}" '
            f'damping="{p.damping_shoulder if large else p.damping_wrist:.12g}"/>\n'
            f'{indent}  <inertial mass="{mass:.12g}" pos="{_vec(com)}" diaginertia="{_vec(inertia)}"/>\n'
            f'{indent}  <geom type="sphere" size="{0.06 if large else 0.045}"/>')
        body_close.append(f"{indent}</body>")
    indent = "  " * (len(JOINTS) + 2)
    tip = _FLANGE + p.tool_length
    payload = (f'{indent}<body name="payload" pos="0 {tip:.12g} 0">\n'
               f'{indent}  <inertial mass="{p.payload:.12g}" pos="0 0 0" diaginertia="1e-4 1e-4 1e-4"/>\n'
               f'{indent}</body>\n') if p.payload > 0 else ""
    tool = (f'{indent}<geom type="capsule" fromto="0 0 0 0 {tip:.12g} 0" size="0.02"/>\n'
            f'{payload}{indent}<site name="tip" pos="0 {tip:.12g} 0" size="0.01"/>')
    actuators = "\n".join(
        f'    <position name="{name}_servo" joint="{name}" kp="{p.kp_shoulder if k < 3 else p.kp_wrist:.12g}" '
        f'ctrlrange="{lo:.12g} {hi:.12g}" forcerange="{-t:.12g} {t:.12g}"/>'
        for k, (name, (lo, hi)) in enumerate(zip(JOINTS, (c[0] for c in _CHAIN)))
        for t in [p.torque_shoulder if k < 3 else p.torque_wrist])
    return f"""<mujoco model="ur5e-like arm">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{p.timestep:.12g}" integrator="implicitfast" gravity="0 0 {-p.gravity:.12g}">
    <flag contact="disable"/>
  </option>
  <default>
    <joint armature="{p.armature:.12g}"/>
    <geom contype="0" conaffinity="0" rgba="0.6 0.6 0.7 1"/>
  </default>
  <worldbody>
    <body name="base">
      <geom type="cylinder" size="0.075 0.04" pos="0 0 0.04"/>
{chr(10).join(body_open)}
{tool}
{chr(10).join(reversed(body_close))}
    </body>
  </worldbody>
  <actuator>
{actuators}
  </actuator>
</mujoco>
"""


class MujocoArm:
    """A MuJoCo arm under gravity: ``fk(q)`` -> settled tip [m], q = servo targets [rad], shape (6,),
    ordered as :data:`JOINTS`."""

    def __init__(self, params: MujocoArmParams | None = None, **kwargs) -> None:
        if params is not None and kwargs:
            raise ValueError("pass either params or keyword fields, not both")
        self.params = p = params if params is not None else MujocoArmParams(**kwargs)
        p.validate()
        try:
            import mujoco
        except ImportError as e:
            raise ImportError("MujocoArm needs MuJoCo: pip install 'marl_ik_cpp[sim]'") from e
        self._mj = mujoco
        self.xml = arm_xml(p)  #: the MJCF text of the arm
        self.model = mujoco.MjModel.from_xml_string(self.xml)  #: the mujoco.MjModel
        self.data = mujoco.MjData(self.model)  #: the simulated state (mujoco.MjData)
        self._kinematic = mujoco.MjData(self.model)  # for kinematic_fk only
        self._tip = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, "tip")
        self.names = list(JOINTS)
        self.lower = np.array([c[0][0] for c in _CHAIN])  #: [rad]
        self.upper = np.array([c[0][1] for c in _CHAIN])  #: [rad]
        self.rest = np.array(REST)  #: [rad]
        self.steps = 0  #: simulation steps taken over all fk calls
        self.calls = 0  #: fk calls
        # The origin of the tile coding: the shoulder (on the pan axis, at the lift joint's height).
        self.origin = np.array(_CHAIN[0][1])  #: [m]
        self.reach = _reach_bound(p.tool_length)  #: [m] a bound on |tip - origin|, tight to 0.1 mm
        self.data.qpos[:] = self.rest
        self.data.ctrl[:] = self.rest
        mujoco.mj_forward(self.model, self.data)

    def _check_q(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (len(JOINTS),):
            raise ValueError(f"q must have shape ({len(JOINTS)},), got {q.shape}")
        if not np.all(np.isfinite(q)):
            raise ValueError(f"q must be finite, got {q.tolist()}")
        return q

    def tip(self) -> np.ndarray:
        """The simulated arm's tip now [m], shape (3,)."""
        return self.data.site_xpos[self._tip].copy()

    def joints(self) -> np.ndarray:
        """The simulated arm's joint angles now [rad], shape (6,) (below the targets by the sag)."""
        return self.data.qpos.copy()

    def fk(self, q) -> np.ndarray:
        """Sets the servo targets to q [rad], shape (6,), lets the arm settle, returns its tip [m]."""
        q = self._check_q(q)
        mj, m, d, p = self._mj, self.model, self.data, self.params
        if not p.keep_state:
            mj.mj_resetData(m, d)
            d.qpos[:] = q
        d.ctrl[:] = q
        self.calls += 1
        v_before = d.qvel.copy()
        for _ in range(0, p.max_steps, p.check_every):
            mj.mj_step(m, d, nstep=p.check_every)
            self.steps += p.check_every
            v = d.qvel
            if d.warning[mj.mjtWarning.mjWARN_BADQACC].number > 0 or not np.all(np.isfinite(v)):
                raise RuntimeError(f"the arm simulation became unstable at q = {q.tolist()}; "
                                   f"lower timestep ({p.timestep})")
            # Settled: every joint is slower than settle_tol, and so is its change of speed over the
            # check (just after a start from rest the speed is 0 but the arm is accelerating).
            if np.max(np.abs(v)) < p.settle_tol and np.max(np.abs(v - v_before)) < p.settle_tol:
                mj.mj_kinematics(m, d)  # site_xpos of the final qpos (mj_step leaves the step's start)
                return self.tip()
            v_before = v.copy()
        raise RuntimeError(f"the arm did not settle within max_steps = {p.max_steps} at q = {q.tolist()}")

    def kinematic_fk(self, q) -> np.ndarray:
        """The tip [m] of the same arm placed at q [rad] without physics (its kinematic model)."""
        q = self._check_q(q)
        self._kinematic.qpos[:] = q
        self._mj.mj_kinematics(self.model, self._kinematic)
        return self._kinematic.site_xpos[self._tip].copy()

    def _robot(self, fk, name: str, locked) -> Robot:
        robot = Robot.from_function(fk, self.lower, self.upper, rest=self.rest, names=self.names,
                                    origin=self.origin, reach=self.reach, name=name)
        return robot.with_locked(list(locked)) if locked else robot

    def robot(self, *, locked=("wrist_3",)) -> Robot:
        """The simulated arm as a Robot (Robot.from_function on fk): limits, rest pose, origin the
        shoulder, the proven reach bound (no fk call spent). wrist_3 turns the tool about its own axis,
        which cannot move the tip, so it is locked by default (like the Baxter's left_w2)."""
        return self._robot(self.fk, "mujoco-ur5e-like", locked)

    def kinematic_robot(self, *, locked=("wrist_3",)) -> Robot:
        """The arm's kinematic model as a Robot (on kinematic_fk): what a model-based IK solves on."""
        return self._robot(self.kinematic_fk, "mujoco-ur5e-like-kinematic", locked)

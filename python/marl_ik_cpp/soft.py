"""A soft arm simulated by PyElastica (a Cosserat rod), to drive through Robot.from_function.

Needs the ``soft`` extra: ``pip install 'marl_ik_cpp[soft]'`` (PyPI ``pyelastica``).

:class:`ElasticaArm` is a cantilevered Cosserat rod standing on the base along +z,
split into ``segments`` equal segments. Each segment has two muscle-like actuators:
bending moments [N m] about the segment's two material axes (d1, d2). A moment M on
segment k is applied as a pair of opposite follower couples, -M on the element before
the segment and +M on its last element, so that the rod between carries the internal
moment M (and bends by about M l_k / EI) while the rest of the rod carries none.
:meth:`ElasticaArm.fk` sets the moments, integrates the rod (position Verlet, with
PyElastica's analytical linear damping) until it settles, and returns its tip: the
solver only ever sees that observed tip, as on a real soft arm.

The rod keeps its state between calls, as a real arm stays where it was: each call
starts from the last equilibrium, so nearby poses settle in a few hundred steps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._core import Robot

__all__ = ["ElasticaArm", "SoftRodParams", "elastica_available"]


def elastica_available() -> bool:
    """True if PyElastica can be imported (the ``soft`` extra is installed)."""
    try:
        import elastica  # noqa: F401
    except ImportError:
        return False
    return True


@dataclass
class SoftRodParams:
    """The rod and its simulation. Units are SI (PyElastica enforces none)."""

    length: float = 0.2            #: [m] rod length
    radius: float = 0.01           #: [m] cross-section radius
    n_elements: int = 8            #: rod elements (a multiple of segments, > 3)
    segments: int = 2              #: actuated segments, two bending moments each
    youngs_modulus: float = 1e6    #: [Pa] a soft elastomer
    density: float = 1000.0        #: [kg/m^3]
    bend_max: float = np.pi / 3    #: the actuator limits bend a lone segment by at most this [rad]
    dt: float = 4e-4               #: [s] time step
    damping: float = 28.0          #: [1/s] uniform damping constant (about twice the first bending mode)
    settle_tol: float = 1e-5       #: [m] settled: at its speed the tip would move less than this in a check
    check_every: int = 50          #: steps between settle checks
    max_steps: int = 200_000       #: steps per call at most (RuntimeError beyond)

    def validate(self) -> None:
        """Raises ValueError naming the first field out of range."""
        for name in ("length", "radius", "youngs_modulus", "density", "bend_max", "dt", "damping", "settle_tol"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {v}")
        if self.segments < 1:
            raise ValueError(f"segments must be >= 1, got {self.segments}")
        if self.n_elements <= 3 or self.n_elements % self.segments:
            raise ValueError(f"n_elements must be > 3 and a multiple of segments ({self.segments}), got "
                             f"{self.n_elements}")
        if self.check_every < 1 or self.max_steps < self.check_every:
            raise ValueError(f"need 1 <= check_every <= max_steps, got {self.check_every} and {self.max_steps}")


class ElasticaArm:
    """A PyElastica Cosserat-rod arm: ``fk(q)`` -> settled tip [m], q = bending moments [N m],
    shape (2 * segments,), ordered (segment 1 about d1, segment 1 about d2, segment 2 ...)."""

    def __init__(self, params: SoftRodParams | None = None, **kwargs) -> None:
        self.params = p = params if params is not None else SoftRodParams(**kwargs)
        if params is not None and kwargs:
            raise ValueError("pass either params or keyword fields, not both")
        p.validate()
        try:
            import elastica as ea
        except ImportError as e:
            raise ImportError("ElasticaArm needs PyElastica: pip install 'marl_ik_cpp[soft]'") from e

        class _Simulator(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping):
            pass

        self._moments = np.zeros((p.segments, 2))  # read by the forcing at every step
        moments, per_segment = self._moments, p.n_elements // p.segments

        class _SegmentMoments(ea.NoForces):
            """Follower couples in the material frame: -M before each segment, +M at its end."""

            def apply_torques(self, system, time=np.float64(0.0)):
                for k in range(moments.shape[0]):
                    first, last = k * per_segment, (k + 1) * per_segment - 1
                    system.external_torques[:2, last] += moments[k]
                    if first > 0:
                        system.external_torques[:2, first - 1] -= moments[k]

        self._sim = _Simulator()
        self._rod = ea.CosseratRod.straight_rod(
            p.n_elements, np.zeros(3), np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]), p.length, p.radius,
            p.density, youngs_modulus=p.youngs_modulus)
        self._sim.append(self._rod)
        self._sim.constrain(self._rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,),
                                             constrained_director_idx=(0,))
        self._sim.add_forcing_to(self._rod).using(_SegmentMoments)
        self._sim.dampen(self._rod).using(ea.AnalyticalLinearDamper, uniform_damping_constant=p.damping,
                                          time_step=p.dt)
        self._sim.finalize()
        self._stepper = ea.PositionVerlet()
        self._time = np.float64(0.0)
        self.steps = 0  #: integration steps taken over all calls
        # EI of the circular section; M = theta EI / l_segment bends a lone segment by theta.
        ei = p.youngs_modulus * np.pi * p.radius**4 / 4
        self.moment_max = float(p.bend_max * ei / (p.length / p.segments))  #: [N m] actuator limit
        self.lower = np.full(2 * p.segments, -self.moment_max)  #: [N m]
        self.upper = np.full(2 * p.segments, self.moment_max)   #: [N m]
        self.names = [f"segment{k + 1}_m{axis}" for k in range(p.segments) for axis in (1, 2)]

    def tip(self) -> np.ndarray:
        """The rod's tip now [m], shape (3,)."""
        return self._rod.position_collection[:, -1].copy()

    def _tip_velocity(self) -> np.ndarray:
        return self._rod.velocity_collection[:, -1].copy()

    def shape(self) -> np.ndarray:
        """The rod's nodes now [m], shape (n_elements + 1, 3), base first."""
        return self._rod.position_collection.T.copy()

    def fk(self, q) -> np.ndarray:
        """Sets the moments q [N m], shape (2 * segments,), lets the rod settle, returns its tip [m]."""
        q = np.asarray(q, dtype=float)
        if q.shape != (2 * self.params.segments,):
            raise ValueError(f"q must have shape ({2 * self.params.segments},), got {q.shape}")
        self._moments[:] = q.reshape(-1, 2)
        p = self.params
        window = p.check_every * p.dt
        v_before = self._tip_velocity()
        for _ in range(0, p.max_steps, p.check_every):
            for _ in range(p.check_every):
                self._time = self._stepper.step(self._sim, self._time, np.float64(p.dt))
            self.steps += p.check_every
            v = self._tip_velocity()
            if not np.all(np.isfinite(v)):
                raise RuntimeError(f"the rod simulation blew up at q = {q.tolist()}; lower dt ({p.dt})")
            # Settled: the tip would move less than settle_tol in a window at its speed, and
            # at its change of speed (just after the moments change, the speed is 0).
            if np.linalg.norm(v) * window < p.settle_tol and np.linalg.norm(v - v_before) * window < p.settle_tol:
                return self.tip()
            v_before = v
        raise RuntimeError(f"the rod did not settle within max_steps = {p.max_steps} at q = {q.tolist()}")

    def robot(self, *, origin=None, reach=None) -> Robot:
        """The arm as a Robot (Robot.from_function on fk). Without origin / reach: the base and
        the rod's length (a rod that does not stretch much never reaches farther; 10 % margin)."""
        return Robot.from_function(self.fk, self.lower, self.upper, names=self.names,
                                   origin=np.zeros(3) if origin is None else origin,
                                   reach=1.1 * self.params.length if reach is None else reach,
                                   name=f"elastica-rod-{self.params.segments}seg")

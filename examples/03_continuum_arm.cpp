// Example 3: a constant-curvature continuum arm, bent by (theta, phi) per section,
// and the STIFF-FLOP-like arm driven by chamber lengths, each solved with its
// SolverConfig::for_robot defaults.
#include <iostream>

#include "marl_ik/models/continuum.hpp"
#include "marl_ik/solver.hpp"

int main() {
  using namespace marl_ik;
  int failures = 0;
  for (const char* preset : {"3x40", "stiff_flop"}) {
    const Robot arm = Robot::continuum(ContinuumParams::preset(preset));
    const Solver solver(arm, SolverConfig::for_robot(arm));
    // a reachable target [m]: the tip at mid-range actuator values, bent off the axis
    Eigen::VectorXd q = 0.5 * (arm.lower() + arm.upper());
    q[0] = arm.lower()[0] + 0.8 * (arm.upper()[0] - arm.lower()[0]);
    const Eigen::Vector3d target = arm.fk(q);
    const SolveResult res = solver.solve(target, /*seed=*/1);
    std::cout << arm.name() << " (" << arm.n_active() << " agents): target " << target.transpose() << " m, status "
              << to_string(res.status) << ", error " << res.error * 1000.0 << " mm, " << res.episodes
              << " episodes\n  q = " << res.q.transpose() << "\n";
    failures += res.reached ? 0 : 1;
  }
  return failures;
}

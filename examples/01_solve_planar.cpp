// Example 1: solve one target for the paper's planar 6-DOF arm.
#include <iostream>

#include "marl_ik/solver.hpp"

int main() {
  using namespace marl_ik;
  const Robot arm = Robot::planar(6, 1.0);  // equal links, 1 m in total, joints in [-pi, pi]
  const Solver solver(arm, SolverConfig::paper_planar());  // Table 1 of the paper

  Eigen::VectorXd q_goal(6);
  q_goal << 0.4, -0.3, 0.5, 0.2, -0.6, 0.3;
  const Eigen::Vector3d target = arm.fk(q_goal);  // a reachable target [m]

  const SolveResult res = solver.solve(target, /*seed=*/1);
  std::cout << "status " << to_string(res.status) << ", error " << res.error * 1000.0 << " mm, "
            << res.episodes << " episodes, " << res.actions << " actions\n"
            << "q = " << res.q.transpose() << " rad\n";
  return res.reached ? 0 : 1;
}

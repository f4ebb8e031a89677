// Example 2: many Baxter targets on a thread pool; each uses seed + i.
#include <iostream>

#include "marl_ik/solver.hpp"

int main() {
  using namespace marl_ik;
  const Robot baxter = Robot::baxter_left_arm();  // shipped URDF, neutral rest pose, left_w2 locked
  const Solver solver(baxter, SolverConfig::paper_baxter());  // Table 3 of the paper

  Eigen::MatrixXd targets(3, 3);
  targets.row(0) = baxter.fk((Eigen::VectorXd(7) << 0.3, -0.4, 0.2, 1.0, 0.1, 0.5, 0.0).finished());
  targets.row(1) = baxter.fk((Eigen::VectorXd(7) << -0.2, 0.1, 0.5, 1.4, -0.3, 0.8, 0.0).finished());
  targets.row(2) = baxter.fk((Eigen::VectorXd(7) << 0.6, -0.8, -0.4, 0.9, 0.4, 1.1, 0.0).finished());

  const std::vector<SolveResult> results = solver.solve_many(targets, /*seed=*/0, /*threads=*/2);
  for (std::size_t i = 0; i < results.size(); ++i) {
    std::cout << "target " << i << ": " << to_string(results[i].status) << ", error "
              << results[i].error * 1000.0 << " mm after " << results[i].episodes << " episodes\n";
  }
  return 0;
}

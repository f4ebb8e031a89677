/// \file kdl_ik.cpp
/// KDL's model-based position IK solvers on a set of targets, for bench/compare.py.
///
///   marl_ik_kdl_ik --robot planar|baxter [--targets FILE] [--max-iter N]
///
/// Reads targets as CSV lines "x,y,z" [m] from FILE or stdin (lines starting
/// with '#' or a letter are skipped). Every solve starts from the robot's rest pose.
///
/// - LMA: KDL::ChainIkSolverPos_LMA with position-only weights L = [1,1,1,0,0,0],
///   eps 1e-5, max 500 iterations (KDL's defaults). LMA ignores joint limits.
/// - NR_JL: KDL::ChainIkSolverPos_NR_JL with ChainFkSolverPos_recursive and
///   ChainIkSolverVel_pinv, joint limits from the robot, eps 1e-6, max 100
///   iterations (KDL's defaults). NR_JL solves a 6-D pose, so its goal is the target
///   position with the orientation of the tip at the rest pose.
///
/// Solvers are built once per run and reused for every target (KDL solvers are
/// not thread-safe; this program is single-threaded). Prints one CSV row per
/// target and solver: solver,index,error,seconds,iterations_or_fk, where error is
/// the position error [m] of the returned q, measured by marl_ik's own FK;
/// iterations_or_fk is LMA's iteration count and NR_JL's number of FK calls.

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include "marl_ik/models/kdl_chain.hpp"
#include "marl_ik/robot.hpp"

namespace {

/// A recursive FK solver that counts its calls (NR_JL calls it once per iteration).
class CountingFk : public KDL::ChainFkSolverPos {
 public:
  explicit CountingFk(const KDL::Chain& chain) : inner_(chain) {}
  int JntToCart(const KDL::JntArray& q, KDL::Frame& out, int segment = -1) override {
    ++calls;
    return inner_.JntToCart(q, out, segment);
  }
  int JntToCart(const KDL::JntArray& q, std::vector<KDL::Frame>& out, int segment = -1) override {
    ++calls;
    return inner_.JntToCart(q, out, segment);
  }
  void updateInternalDataStructures() override { inner_.updateInternalDataStructures(); }
  long long calls = 0;

 private:
  KDL::ChainFkSolverPos_recursive inner_;
};

std::vector<Eigen::Vector3d> read_targets(std::istream& in) {
  std::vector<Eigen::Vector3d> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || std::isalpha(static_cast<unsigned char>(line[0]))) continue;
    for (char& c : line) {
      if (c == ',') c = ' ';
    }
    std::istringstream fields(line);
    Eigen::Vector3d p;
    if (!(fields >> p[0] >> p[1] >> p[2])) {
      throw std::invalid_argument("targets: cannot read x,y,z from line '" + line + "'");
    }
    out.push_back(p);
  }
  return out;
}

KDL::JntArray to_kdl(const Eigen::VectorXd& v) {
  KDL::JntArray a(static_cast<unsigned int>(v.size()));
  a.data = v;
  return a;
}

int usage() {
  std::cerr << "usage: marl_ik_kdl_ik --robot planar|baxter [--targets FILE] [--max-iter-lma N] "
               "[--max-iter-nr N]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string robot_name, path;
  int max_iter_lma = 500, max_iter_nr = 100;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) return usage();
    if (arg == "--robot") robot_name = argv[++i];
    else if (arg == "--targets") path = argv[++i];
    else if (arg == "--max-iter-lma") max_iter_lma = std::stoi(argv[++i]);
    else if (arg == "--max-iter-nr") max_iter_nr = std::stoi(argv[++i]);
    else return usage();
  }
  if (robot_name != "planar" && robot_name != "baxter") return usage();
  const marl_ik::Robot robot =
      robot_name == "planar" ? marl_ik::Robot::planar() : marl_ik::Robot::baxter_left_arm();

  std::vector<Eigen::Vector3d> targets;
  if (path.empty() || path == "-") {
    targets = read_targets(std::cin);
  } else {
    std::ifstream file(path);
    if (!file) {
      std::cerr << "cannot open targets file '" << path << "'\n";
      return 1;
    }
    targets = read_targets(file);
  }

  const KDL::Chain& chain = *marl_ik::kdl_chain(robot);  // both robots are KDL chains
  const KDL::JntArray rest = to_kdl(robot.rest());
  const KDL::JntArray q_min = to_kdl(robot.lower());
  const KDL::JntArray q_max = to_kdl(robot.upper());

  Eigen::Matrix<double, 6, 1> weights;
  weights << 1, 1, 1, 0, 0, 0;
  KDL::ChainIkSolverPos_LMA lma(chain, weights, 1e-5, max_iter_lma);

  CountingFk fk(chain);
  KDL::ChainIkSolverVel_pinv vel(chain);
  KDL::ChainIkSolverPos_NR_JL nr_jl(chain, q_min, q_max, fk, vel, static_cast<unsigned int>(max_iter_nr), 1e-6);

  KDL::ChainFkSolverPos_recursive rest_fk(chain);
  KDL::Frame rest_frame;
  rest_fk.JntToCart(rest, rest_frame);

  KDL::JntArray q_out(chain.getNrOfJoints());
  using Clock = std::chrono::steady_clock;
  std::printf("solver,index,error,seconds,iterations_or_fk\n");
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const Eigen::Vector3d& t = targets[i];
    const KDL::Frame goal(rest_frame.M, KDL::Vector(t[0], t[1], t[2]));

    auto start = Clock::now();
    lma.CartToJnt(rest, goal, q_out);
    double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    double error = (robot.fk(q_out.data) - t).norm();
    std::printf("kdl_lma,%zu,%.9g,%.9g,%d\n", i, error, seconds, lma.lastNrOfIter);

    fk.calls = 0;
    start = Clock::now();
    nr_jl.CartToJnt(rest, goal, q_out);
    seconds = std::chrono::duration<double>(Clock::now() - start).count();
    // NR_JL may leave q outside the limits only by its clamping rule; Robot::fk checks finiteness.
    error = (robot.fk(q_out.data) - t).norm();
    std::printf("kdl_nr_jl,%zu,%.9g,%.9g,%lld\n", i, error, seconds, fk.calls);
  }
  return 0;
}

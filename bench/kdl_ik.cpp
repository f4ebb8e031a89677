/// \file kdl_ik.cpp
/// KDL's model-based IK solvers on a set of targets, for bench/compare.py and
/// bench/precision.py (positions) and bench/pose_anchor.py (poses).
///
///   marl_ik_kdl_ik --robot ROBOT [--targets FILE] [--max-iter-lma N] [--max-iter-nr N]
///   marl_ik_kdl_ik --poses --robot ROBOT [--base-link B --tip-link T] [--targets FILE]
///                  [--restarts N] [--seed S] [--radius R] [--tolerance RAD] [--rotation-weight W]
///
/// ROBOT: planar, baxter (left_w2 locked), baxter7 (all seven joints) or, with --poses,
/// any spec the core reads (a URDF path with --base-link and --tip-link).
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
///
/// Pose mode (--poses): targets of 7 values x,y,z,qw,qx,qy,qz read by the core's reader
/// (targets_file.hpp; a header and an id column allowed, quaternions checked); every
/// joint of the chain moves (no locked joints). LMA: weights L = [1,1,1,w,w,w] (w =
/// --rotation-weight, default 1: a radian weighs a metre), eps 1e-5, and since it ignores
/// the limits, each revolute joint it leaves outside them is moved by whole turns (2 pi,
/// the same frame) into them where it can. NR_JL: the full frame, limits clamped. A start
/// that does not reach --radius [m] (default 1e-3) and --tolerance [rad] (default 0.5 deg)
/// within the limits is followed by up to --restarts starts at uniform in-limit joint values
/// (std::mt19937_64 seeded with seed + index); the answer is the first that reaches, else
/// the closest (|dp| + |angle| x 1 m). Prints solver,index,error,angle_error,seconds,
/// iterations_or_fk,within_limits,starts: error [m] and angle_error [rad] measured by
/// marl_ik's own FK (Robot::fk_pose), seconds over all starts, iterations or FK calls
/// summed over the starts.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <stdexcept>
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
#include "marl_ik/pose.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/robot_spec.hpp"
#include "marl_ik/targets_file.hpp"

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
  std::cerr << "usage: marl_ik_kdl_ik --robot planar|baxter|baxter7 [--targets FILE] [--max-iter-lma N] "
               "[--max-iter-nr N]\n"
               "       marl_ik_kdl_ik --poses --robot ROBOT [--base-link B --tip-link T] [--targets FILE]\n"
               "                      [--restarts N] [--seed S] [--radius R] [--tolerance RAD] "
               "[--rotation-weight W]\n";
  return 2;
}

/// Options of pose mode.
struct PoseOptions {
  int max_iter_lma = 500, max_iter_nr = 100, restarts = 0;
  unsigned long long seed = 0;
  double radius = 1e-3, tolerance = 0.5 * M_PI / 180.0, rotation_weight = 1.0;
};

/// What one solver gives for one pose target.
struct PoseAnswer {
  Eigen::VectorXd q;
  double error = INFINITY, angle = INFINITY;
  bool within = false;
  long long work = 0;  // iterations (LMA) or FK calls (NR_JL), over the starts
  int starts = 0;
};

bool within_limits(const marl_ik::Robot& robot, const Eigen::VectorXd& q) {
  return (q.array() >= robot.lower().array()).all() && (q.array() <= robot.upper().array()).all();
}

/// Revolute joints outside their limits moved by whole turns into them, where a whole turn fits.
void wrap_into_limits(const KDL::Chain& chain, const marl_ik::Robot& robot, Eigen::VectorXd& q) {
  int j = 0;
  for (unsigned int s = 0; s < chain.getNrOfSegments(); ++s) {
    const KDL::Joint& joint = chain.getSegment(s).getJoint();
    if (joint.getType() == KDL::Joint::None) continue;
    const bool revolute = joint.getType() == KDL::Joint::RotAxis || joint.getType() == KDL::Joint::RotX ||
                          joint.getType() == KDL::Joint::RotY || joint.getType() == KDL::Joint::RotZ;
    const double lo = robot.lower()[j], hi = robot.upper()[j];
    if (revolute && (q[j] < lo || q[j] > hi)) {
      const double turned = q[j] + 2.0 * M_PI * std::ceil((lo - q[j]) / (2.0 * M_PI));  // the first >= lo
      if (turned <= hi) q[j] = turned;
    }
    ++j;
  }
}

/// KDL LMA and NR_JL on 7-value pose targets (see the file comment).
int run_poses(const marl_ik::Robot& robot, const marl_ik::TargetRows& rows, const PoseOptions& o) {
  if (!rows.poses()) {
    std::cerr << rows.source << ": --poses needs 7 values per target (x,y,z,qw,qx,qy,qz), got "
              << rows.targets.cols() << "\n";
    return 2;
  }
  const KDL::Chain* chain_ptr = marl_ik::kdl_chain(robot);
  if (!chain_ptr || static_cast<int>(chain_ptr->getNrOfJoints()) != robot.n_joints()) {
    std::cerr << "robot '" << robot.name() << "' is not a KDL chain of its joints (mimic joints?)\n";
    return 2;
  }
  if (robot.n_active() != robot.n_joints()) {
    std::cerr << "robot '" << robot.name() << "' has locked joints; pose mode moves every joint of the chain\n";
    return 2;
  }
  const KDL::Chain& chain = *chain_ptr;
  const std::vector<marl_ik::Target> targets = marl_ik::targets_of_rows(rows);
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1, 1, 1, o.rotation_weight, o.rotation_weight, o.rotation_weight;
  KDL::ChainIkSolverPos_LMA lma(chain, weights, 1e-5, o.max_iter_lma);
  CountingFk fk(chain);
  KDL::ChainIkSolverVel_pinv vel(chain);
  KDL::ChainIkSolverPos_NR_JL nr_jl(chain, to_kdl(robot.lower()), to_kdl(robot.upper()), fk, vel,
                                    static_cast<unsigned int>(o.max_iter_nr), 1e-6);
  KDL::JntArray q_out(chain.getNrOfJoints());
  using Clock = std::chrono::steady_clock;

  auto measure = [&](const marl_ik::Target& t, PoseAnswer& a, const Eigen::VectorXd& q) {
    const Eigen::Matrix4d frame = robot.fk_pose(q);
    const double error = (frame.topRightCorner<3, 1>() - t.position).norm();
    const double angle = marl_ik::rotation_error(frame.topLeftCorner<3, 3>(), *t.rotation).norm();
    const bool within = within_limits(robot, q);
    const bool reached = within && error <= o.radius && angle <= o.tolerance;
    const bool best_reached = a.within && a.error <= o.radius && a.angle <= o.tolerance;
    if (!best_reached && (reached || error + angle < a.error + a.angle || a.q.size() == 0)) {
      a.q = q;
      a.error = error;
      a.angle = angle;
      a.within = within;
    }
    return reached;
  };

  std::printf("solver,index,error,angle_error,seconds,iterations_or_fk,within_limits,starts\n");
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const marl_ik::Target& t = targets[i];
    const KDL::Frame goal(KDL::Rotation((*t.rotation)(0, 0), (*t.rotation)(0, 1), (*t.rotation)(0, 2),
                                        (*t.rotation)(1, 0), (*t.rotation)(1, 1), (*t.rotation)(1, 2),
                                        (*t.rotation)(2, 0), (*t.rotation)(2, 1), (*t.rotation)(2, 2)),
                          KDL::Vector(t.position[0], t.position[1], t.position[2]));
    for (const char* solver : {"kdl_lma", "kdl_nr_jl"}) {
      const bool is_lma = std::string(solver) == "kdl_lma";
      std::mt19937_64 rng(o.seed + i);
      PoseAnswer a;
      const auto start = Clock::now();
      for (int k = 0; k <= o.restarts; ++k) {
        Eigen::VectorXd q0 = robot.rest();
        if (k > 0) {
          for (int j = 0; j < robot.n_joints(); ++j) {
            q0[j] = std::uniform_real_distribution<double>(robot.lower()[j], robot.upper()[j])(rng);
          }
        }
        ++a.starts;
        if (is_lma) {
          lma.CartToJnt(to_kdl(q0), goal, q_out);
          a.work += lma.lastNrOfIter;
        } else {
          fk.calls = 0;
          nr_jl.CartToJnt(to_kdl(q0), goal, q_out);
          a.work += fk.calls;
        }
        Eigen::VectorXd q = q_out.data;
        if (is_lma) wrap_into_limits(chain, robot, q);
        if (!q.allFinite()) continue;
        if (measure(t, a, q)) break;
      }
      const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
      std::printf("%s,%zu,%.9g,%.9g,%.9g,%lld,%s,%d\n", solver, i, a.error, a.angle, seconds, a.work,
                  a.within ? "true" : "false", a.starts);
    }
  }
  return 0;
}

/// The robot of --robot: planar, baxter, baxter7 (no locks) or a spec the core reads.
marl_ik::Robot make_robot(const marl_ik::RobotArgs& args) {
  if (args.robot == "baxter7") return marl_ik::Robot::baxter_left_arm().with_locked({});
  return marl_ik::parse_robot_spec(args).build();
}

}  // namespace

int main(int argc, char** argv) {
  marl_ik::RobotArgs robot_args;
  std::string path;
  bool poses = false;
  PoseOptions o;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--poses") {
        poses = true;
        continue;
      }
      if (i + 1 >= argc) return usage();
      if (arg == "--robot") robot_args.robot = argv[++i];
      else if (arg == "--base-link") robot_args.base_link = argv[++i];
      else if (arg == "--tip-link") robot_args.tip_link = argv[++i];
      else if (arg == "--targets") path = argv[++i];
      else if (arg == "--max-iter-lma") o.max_iter_lma = std::stoi(argv[++i]);
      else if (arg == "--max-iter-nr") o.max_iter_nr = std::stoi(argv[++i]);
      else if (arg == "--restarts") o.restarts = std::stoi(argv[++i]);
      else if (arg == "--seed") o.seed = std::stoull(argv[++i]);
      else if (arg == "--radius") o.radius = std::stod(argv[++i]);
      else if (arg == "--tolerance") o.tolerance = std::stod(argv[++i]);
      else if (arg == "--rotation-weight") o.rotation_weight = std::stod(argv[++i]);
      else return usage();
    }
  } catch (const std::logic_error&) {  // std::stoi and friends: not a number, out of range
    return usage();
  }
  if (o.restarts < 0) return usage();
  const std::string& robot_name = robot_args.robot;
  if (poses) {
    try {
      const marl_ik::Robot robot = make_robot(robot_args);
      std::ostringstream text;
      if (path.empty() || path == "-") text << std::cin.rdbuf();
      const marl_ik::TargetRows rows = path.empty() || path == "-"
                                           ? marl_ik::parse_targets(text.str(), marl_ik::TargetFormat::Text, "<stdin>")
                                           : marl_ik::read_targets(path);
      return run_poses(robot, rows, o);
    } catch (const std::exception& e) {
      std::cerr << "marl_ik_kdl_ik: " << e.what() << "\n";
      return 2;
    }
  }
  if (robot_name != "planar" && robot_name != "baxter" && robot_name != "baxter7") return usage();
  const int max_iter_lma = o.max_iter_lma, max_iter_nr = o.max_iter_nr;
  const marl_ik::Robot robot = robot_name == "planar" ? marl_ik::Robot::planar()
                               : robot_name == "baxter" ? marl_ik::Robot::baxter_left_arm()
                                                        : marl_ik::Robot::baxter_left_arm().with_locked({});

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

// The help texts of `marl_ik` (cli.hpp: help_text, usage_hint, version_text).

#include "cli.hpp"

#include <string>

namespace marl_ik::cli {

// ---------------------------------------------------------------------------
// Help
// ---------------------------------------------------------------------------

namespace {

std::string robot_help() {
  return "Robot (the same spellings as python -m marl_ik_cpp):\n"
         "  --robot ROBOT    one of:\n" +
         robot_spec_help() +
         "  --base-link LINK URDF only, required: base link of the chain (also --base)\n"
         "  --tip-link LINK  URDF only, required: tip link of the chain (also --tip)\n"
         "  --joints N       planar only: number of joints, as planar:N\n"
         "  --length L       planar only: total arm length [m], as planar:N:L\n"
         "  --lock JOINT     hold JOINT at its rest value; repeatable; adds to the robot's\n"
         "                   own locks (baxter locks left_w2)\n"
         "  --verbose        print the warnings of URDF loading (urdfdom, kdl_parser) on stderr\n"
         "The config is SolverConfig::for_robot: paper_planar() (Table 1) with r_max = the\n"
         "arm's reach for planar arms, paper_baxter() (Table 3) for 3-D chains, and\n"
         "paper_baxter() with increments scaled to the actuator ranges for continuum arms\n"
         "(docs/arms.md).\n";
}

const char* const kConfigHelp =
    "Solver settings (applied in order to the robot's config; the rules between fields,\n"
    "such as r_min < r_max, are checked once all are set):\n"
    "  --set KEY=VALUE  any SolverConfig field, repeatable: --set alpha=0.05,\n"
    "                   --set tiles=40,24,1, --set trace_mode=accumulating\n"
    "  --episodes N     the same as --set episodes=N\n"
    "  --steps N        --set steps=N\n"
    "  --tilings N      --set tilings=N\n"
    "  --alpha A        --set alpha=A\n"
    "  --epsilon E      --set epsilon=E\n"
    "  --lambda L       --set lambda_=L\n"
    "  --gamma G        --set gamma=G\n"
    "  --radius R       --set target_radius=R [m]; below refine_below (8 mm) the precise\n"
    "                   pipeline runs: learners approach, a model-free finish ends (docs/algorithm.md);\n"
    "                   --set mode=precise runs it at any radius, --set mode=paper never\n"
    "  --traces accumulating|replacing   --set trace_mode=...\n"
    "  --no-reward-guided   --set reward_guided=false: every episode starts at the rest pose\n"
    "  --attempts N     --set attempts=N: beyond the paper, fresh learners (new seeds)\n"
    "                   tried in turn until one reaches the goal (default 1, the paper)\n"
    "  --max-seconds S  --set max_seconds=S: time budget per solve [s] (status time_limit)\n"
    "  --seed N         random seed, a non-negative integer (default 0)\n"
    "  --threads N      sweep: worker threads, 0 = all cores (default); solve ignores it\n";

const char* const kExitHelp =
    "Exit status: 0 on success, whether or not the target was reached (see status);\n"
    "2 for a bad command line or a bad or missing input file.\n";

std::string field_list() {
  std::string out;
  for (const auto& name : config_field_names()) out += (out.empty() ? "" : ", ") + name;
  return "SolverConfig fields: " + out + "\n";
}

std::string general_help() {
  return std::string(
             "marl_ik: model-free inverse kinematics by multi-agent Sarsa(lambda)\n"
             "(Ansari et al. 2016): one learning agent per joint, one global reward.\n"
             "\n"
             "Usage:\n"
             "  marl_ik solve --robot ROBOT --target X Y [Z] [--orientation QW QX QY QZ | --direction X Y Z]\n"
             "                [options]\n"
             "  marl_ik sweep --robot ROBOT --targets FILE --out FILE.csv [options]\n"
             "  marl_ik solve --help | marl_ik sweep --help\n"
             "  marl_ik --help | -h\n"
             "  marl_ik --version\n"
             "\n") +
         robot_help() + "\n" + kConfigHelp + field_list() + "\n" + kExitHelp;
}

std::string solve_help() {
  return std::string(
             "Usage: marl_ik solve --robot ROBOT [--base-link LINK --tip-link LINK] --target X Y [Z]\n"
             "                     [--orientation QW QX QY QZ | --direction X Y Z]\n"
             "                     [--seed N] [--json] [solver settings]\n"
             "\n"
             "Solves one target and prints status, error [mm], q [rad], tip position [m],\n"
             "episodes, actions and the other fields of the result; for an oriented target\n"
             "also angle_error [deg] and the tip's rotation.\n"
             "\n"
             "  --target X Y [Z] target position [m] in the base frame; X Y only for planar arms\n"
             "  --orientation QW QX QY QZ\n"
             "                   a pose target: the tip's orientation as a unit quaternion\n"
             "                   (w first; norm within 1e-3 of 1, then normalised). Reached within\n"
             "                   target_radius and orientation_tolerance (--set orientation_tolerance=\n"
             "                   RAD, default 0.5 deg); needs an arm with tip frames (URDF, baxter,\n"
             "                   continuum), not a planar one (docs/pose.md)\n"
             "  --direction X Y Z\n"
             "                   a direction target: the tool axis (the tip's z) points along this\n"
             "                   vector (not of length 0) and may spin about it\n"
             "  --json           print one JSON object instead: robot, seed, status, reached,\n"
             "                   error [m], q [rad], position [m], target [m], episodes, actions,\n"
             "                   fk_evaluations, goal_hits, attempts, target_distance [m],\n"
             "                   reach [m], seconds [s], config; oriented targets add\n"
             "                   angle_error [rad] and rotation (3 x 3, rows)\n"
             "\n") +
         robot_help() + "\n" + kConfigHelp + "\n" + kExitHelp;
}

std::string sweep_help() {
  return std::string(
             "Usage: marl_ik sweep --robot ROBOT [--base-link LINK --tip-link LINK] --targets FILE\n"
             "                     --out FILE.csv [--seed N] [--threads N] [solver settings]\n"
             "\n"
             "Solves every target of a file; target i (counting from 0) uses seed + i, so\n"
             "the results do not depend on --threads. Targets are read, solved and written\n"
             "in blocks, so memory does not grow with their number.\n"
             "\n"
             "  --targets FILE   input, the same files as python -m marl_ik_cpp reads:\n"
             "                   .csv/.txt: one target [m] per line, values separated by commas\n"
             "                   or whitespace, an optional header x,y or x,y,z (an id column\n"
             "                   may come first), '#' comments; .json: a list of [x, y(, z)]\n"
             "                   or {\"targets\": [...]}; .npy: float64/float32, shape (N, 2|3|7).\n"
             "                   Poses: 7 values x,y,z,qw,qx,qy,qz (header x,y,z,qw,qx,qy,qz), the\n"
             "                   orientation a unit quaternion (w first, norm within 1e-3 of 1)\n"
             "  --out FILE.csv   output, one row per target: index,x,y,z,seed,status,\n"
             "                   reached,error,episodes,actions,q0..q{n-1} (error [m],\n"
             "                   q [rad]); for poses index,x,y,z,qw,qx,qy,qz,seed,status,\n"
             "                   reached,error,angle_error,episodes,... (angle_error [rad]).\n"
             "                   A regular file is written to a temporary file and\n"
             "                   renamed once every target has run, so a failed run leaves\n"
             "                   what was there; a symlink is followed; devices and FIFOs\n"
             "                   (/dev/stdout, a pipe) are written as the rows come. --out\n"
             "                   may not be the --targets file.\n"
             "\n"
             "Prints one summary line: targets reached and mean error [mm] (poses: and [deg]).\n"
             "\n") +
         robot_help() + "\n" + kConfigHelp + "\n" + kExitHelp;
}

}  // namespace

std::string help_text(Command topic) {
  if (topic == Command::Solve) return solve_help();
  if (topic == Command::Sweep) return sweep_help();
  return general_help();
}

std::string usage_hint(const std::vector<std::string>& args) {
  const std::string command = args.empty() ? "" : args[0];
  if (command == "solve") {
    return "usage: marl_ik solve --robot ROBOT --target X Y [Z] [--orientation QW QX QY QZ] [options]; "
           "see 'marl_ik solve --help'";
  }
  if (command == "sweep") {
    return "usage: marl_ik sweep --robot ROBOT --targets FILE --out FILE.csv [options]; "
           "see 'marl_ik sweep --help'";
  }
  return "usage: marl_ik solve|sweep --robot ROBOT ... ; see 'marl_ik --help'";
}

std::string version_text() { return std::string("marl_ik ") + MARL_IK_VERSION; }

}  // namespace marl_ik::cli

// What `marl_ik` writes: the solve report (text or JSON), the sweep CSV and its summary
// line, and the check of the --out path (cli.hpp).

#include "cli.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <stdexcept>
#include <string>

#include "marl_ik/output_file.hpp"
#include "marl_ik/result_format.hpp"

namespace marl_ik::cli {

// ---------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------

namespace {

std::string millimetres(double metres) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.3f mm", metres * 1000.0);
  return buffer;
}

}  // namespace

std::string format_solve_text(const std::string& robot_name, uint64_t seed, const SolveResult& r) {
  return "robot:           " + robot_name + "\nseed:            " + std::to_string(seed) + "\n" + to_string(r);
}

std::string format_solve_json(const std::string& robot_name, uint64_t seed, const SolveResult& r,
                              const SolverConfig& config) {
  const std::string fields = to_json(r);  // "{...}"
  return "{\"robot\":" + json_quote(robot_name) + ",\"seed\":" + std::to_string(seed) + "," +
         fields.substr(1, fields.size() - 2) + ",\"config\":" + to_json(config) + "}\n";
}

std::string sweep_csv_header(int n_joints, bool poses) {
  std::string out = poses ? "index,x,y,z,qw,qx,qy,qz,seed,status,reached,error,angle_error,episodes,actions"
                          : "index,x,y,z,seed,status,reached,error,episodes,actions";
  for (int j = 0; j < n_joints; ++j) out += ",q" + std::to_string(j);
  return out + "\n";
}

namespace {

/// A sweep row; `quaternion` (pose targets) adds its four values and the angle error.
std::string csv_row(long long index, uint64_t seed, const SolveResult& r, const Eigen::Vector4d* quaternion) {
  std::string out = std::to_string(index) + "," + format_double(r.target.x()) + "," + format_double(r.target.y()) +
                    "," + format_double(r.target.z());
  if (quaternion) {
    for (int k = 0; k < 4; ++k) out += "," + format_double((*quaternion)[k]);
  }
  out += "," + std::to_string(seed) + "," + to_string(r.status) + "," + (r.reached ? "true" : "false") + "," +
         format_double(r.error);
  if (quaternion) out += "," + format_double(r.angle_error);
  out += "," + std::to_string(r.episodes) + "," + std::to_string(r.actions);
  for (Eigen::Index j = 0; j < r.q.size(); ++j) out += "," + format_double(r.q[j]);
  return out + "\n";
}

}  // namespace

std::string sweep_csv_row(long long index, uint64_t seed, const SolveResult& r) {
  return csv_row(index, seed, r, nullptr);
}

std::string sweep_csv_row(long long index, uint64_t seed, const SolveResult& r, const Eigen::Vector4d& quaternion) {
  return csv_row(index, seed, r, &quaternion);
}

void SweepSummary::add(const SolveResult& r) {
  ++targets;
  reached += r.reached ? 1 : 0;
  error_sum += r.error;
  if (r.oriented) {
    ++oriented;
    angle_sum += r.angle_error;
  }
}

std::string SweepSummary::text(const std::string& out_path) const {
  const double mean = targets == 0 ? 0.0 : error_sum / static_cast<double>(targets);
  std::string angle;
  if (oriented > 0) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, " and %.3f deg", angle_sum / static_cast<double>(oriented) * 180.0 / M_PI);
    angle = buffer;
  }
  return "reached " + std::to_string(reached) + " of " + std::to_string(targets) + " targets, mean error " +
         millimetres(mean) + angle + ", wrote " + out_path + "\n";
}

void check_out(const std::string& path, const std::string& input) {
  try {
    OutputFile::check(path, "--out", input, "--targets");
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }
}

}  // namespace marl_ik::cli

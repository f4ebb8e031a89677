// What `marl_ik` writes: the solve report (text or JSON), the sweep CSV and its summary
// line, and the --out file that never destroys what was there (cli.hpp).

#include "cli.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <string>

#include "marl_ik/result_format.hpp"

namespace marl_ik::cli {

namespace fs = std::filesystem;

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

// ---------------------------------------------------------------------------
// The --out file
// ---------------------------------------------------------------------------

namespace {

bool same_regular_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return S_ISREG(sa.st_mode) && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

/// The folder that will hold `file` (a new path or a regular file).
fs::path folder_of(const fs::path& file) { return file.parent_path().empty() ? fs::path(".") : file.parent_path(); }

}  // namespace

void OutputFile::check(const std::string& path, const std::string& input) {
  if (path.empty()) throw UsageError("--out must not be empty");
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);  // follows links
  if (fs::is_directory(status)) throw UsageError("--out '" + path + "' is a directory");
  if (!input.empty() && same_regular_file(path, input)) {
    throw UsageError("--out '" + path + "' is the same file as --targets '" + input +
                     "': the results would overwrite the targets");
  }
  if (fs::exists(status) && !fs::is_regular_file(status)) return;  // a device or FIFO: written through
  if (!fs::exists(status) && fs::is_symlink(fs::symlink_status(path, ec))) return;  // dangling: written through
  // A new file or a regular one (through a link: its target) is renamed into its folder.
  const fs::path folder = folder_of(fs::exists(status) ? fs::canonical(path, ec) : fs::path(path));
  if (!fs::is_directory(folder)) {
    throw UsageError("--out '" + path + "': folder '" + folder.string() + "' does not exist");
  }
  if (::access(folder.c_str(), W_OK) != 0) {
    throw UsageError("--out '" + path + "': folder '" + folder.string() + "' is not writable");
  }
}

OutputFile::OutputFile(const std::string& path, const std::string& input) : path_(path), final_(path) {
  check(path, input);
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  const bool is_link = fs::is_symlink(fs::symlink_status(path, ec));
  const bool through = (fs::exists(status) && !fs::is_regular_file(status)) || (is_link && !fs::exists(status));
  if (through) {  // a device, FIFO or socket; or a dangling link, whose target the open creates
    stream_.open(path, std::ios::binary | std::ios::out | std::ios::trunc);
    if (!stream_) throw std::runtime_error("cannot open --out '" + path + "' for writing");
    return;
  }
  if (is_link) final_ = fs::canonical(path).string();  // replace the link's target, keep the link
  const fs::path target(final_);
  std::string name = (folder_of(target) / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw std::runtime_error("cannot create a temporary file beside '" + final_ + "'");
  struct stat old {};
  mode_t mode = 0;
  if (::stat(final_.c_str(), &old) == 0) {
    mode = old.st_mode & 07777;  // keep the permissions of the file it replaces
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  ::fchmod(fd, mode);
  ::close(fd);
  temporary_ = name;
  stream_.open(temporary_, std::ios::binary | std::ios::out | std::ios::trunc);
  if (!stream_) {  // the destructor does not run for a constructor that throws
    std::error_code ignored;
    fs::remove(temporary_, ignored);
    throw std::runtime_error("cannot write the temporary file '" + name + "'");
  }
}

OutputFile::~OutputFile() {
  if (!committed_ && !temporary_.empty()) {
    stream_.close();
    std::error_code ignored;
    fs::remove(temporary_, ignored);
  }
}

std::ostream& OutputFile::stream() {
  if (!stream_) throw std::runtime_error("cannot write --out '" + path_ + "'");
  return stream_;
}

void OutputFile::commit() {
  stream_.flush();
  stream_.close();
  if (!stream_) throw std::runtime_error("cannot write --out '" + path_ + "'");
  if (!temporary_.empty()) {
    std::error_code error;
    fs::rename(temporary_, final_, error);
    if (error) throw std::runtime_error("cannot rename '" + temporary_ + "' to '" + final_ + "': " + error.message());
  }
  committed_ = true;
}

}  // namespace marl_ik::cli

#pragma once
/// \file targets_file.hpp
/// The one reader of target files, used by `marl_ik sweep --targets`,
/// `python -m marl_ik_cpp experiment sweep --targets` and
/// marl_ik_cpp.targets.load_targets. Formats, by file extension:
///
/// - `.npy`: float64 or float32, C order, shape (N, 2), (N, 3) or (N, 7).
/// - `.json`: a list of [x, y], [x, y, z] or [x, y, z, qw, qx, qy, qz], or an object
///   whose "targets" is one.
/// - anything else (`.csv`, `.txt`): one target per line, values separated by
///   commas or by whitespace. An optional header names the columns: x,y or
///   x,y,z or x,y,z,qw,qx,qy,qz, optionally after an id column (ignored). '#'
///   starts a comment; blank lines are skipped; a UTF-8 byte-order mark is skipped.
///
/// Every row has as many values as the header or the first row: 2 (x, y), 3
/// (x, y, z) or 7, a pose: the position [m] and the orientation as a quaternion
/// (w, x, y, z), w the scalar part (pose.hpp), which must be of norm 1 within
/// kQuaternionNormTolerance (1e-3: values printed with 4 decimals pass). The
/// quaternion is kept as written; pose_targets() normalises it. Refused, naming
/// the file and line (NPY: the row) (std::invalid_argument): an empty cell, a row
/// with fewer or more values than the others, a ';'-separated line, a value that
/// is not a finite number, a quaternion that is not of unit norm, a file without targets.

#include <Eigen/Core>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "marl_ik/task.hpp"

namespace marl_ik {

/// Values of a pose row: x, y, z [m], qw, qx, qy, qz.
inline constexpr int kPoseColumns = 7;

/// How a target file is read; target_format() picks it from the extension.
enum class TargetFormat { Text, Json, Npy };

/// Npy for ".npy", Json for ".json" (any case), else Text.
TargetFormat target_format(const std::string& path);

/// A block of targets read from a file.
struct TargetRows {
  Eigen::MatrixXd targets;       ///< shape N x dims: 2 or 3 ([m]), or 7 (x, y, z [m], qw, qx, qy, qz)
  std::vector<long long> lines;  ///< 1-based line of each row (NPY: 0-based row index), size N
  std::string source;            ///< the file, as named in messages
  bool numbered_rows = false;    ///< true for NPY: `lines` holds row indices, not lines

  /// "SOURCE:LINE" of row i, or "SOURCE: row K" (NPY), for messages about that target.
  std::string where(Eigen::Index i) const;
  /// True for rows of 7 values: poses.
  bool poses() const { return targets.cols() == kPoseColumns; }
};

/// The rows of `rows` as targets: a position (a 2-value row gets z = 0), or for 7
/// values a pose, its rotation that of the (normalised) quaternion. Errors name rows.where(i).
std::vector<Target> targets_of_rows(const TargetRows& rows);

/// Reads a target file block by block, so that memory does not grow with the
/// file (CSV/TXT and NPY stream; JSON is parsed whole). Errors are
/// std::invalid_argument "SOURCE:LINE: ..."; a missing file is FileNotFoundError.
class TargetFileReader {
 public:
  /// Opens `path`; the format comes from its extension.
  explicit TargetFileReader(const std::string& path);
  /// Reads `text` (the content of a file) as `format`; `source` names it in messages.
  TargetFileReader(const std::string& text, TargetFormat format, const std::string& source);
  ~TargetFileReader();
  TargetFileReader(const TargetFileReader&) = delete;
  TargetFileReader& operator=(const TargetFileReader&) = delete;

  /// Reads up to `max_rows` (>= 1) targets into `out`; false (and `out` empty)
  /// once the file is done. Throws for a bad row, and at the end for a file without targets.
  bool next(std::size_t max_rows, TargetRows& out);
  /// 2, 3 or 7 once known (after the header or the first row), else 0.
  int dims() const;

  struct Impl;  // one per format (targets_file.cpp)

 private:
  std::unique_ptr<Impl> impl_;
};

/// Every target of the file at `path`, shape N x 2, N x 3 or N x 7.
TargetRows read_targets(const std::string& path);
/// Every target of `text` read as `format`.
TargetRows parse_targets(const std::string& text, TargetFormat format, const std::string& source);

}  // namespace marl_ik

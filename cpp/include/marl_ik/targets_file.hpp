#pragma once
/// \file targets_file.hpp
/// The one reader of target files, used by `marl_ik sweep --targets`,
/// `python -m marl_ik_cpp experiment sweep --targets` and
/// marl_ik_cpp.targets.load_targets. Formats, by file extension:
///
/// - `.npy`: float64 or float32, C order, shape (N, 2) or (N, 3).
/// - `.json`: a list of [x, y] or [x, y, z], or an object whose "targets" is one.
/// - anything else (`.csv`, `.txt`): one target per line, values separated by
///   commas or by whitespace. An optional header names the columns: x,y or
///   x,y,z, optionally after an id column (ignored). '#' starts a comment; blank
///   lines are skipped; a UTF-8 byte-order mark is skipped.
///
/// Every row has as many values as the header or the first row: 2 (x, y) or 3
/// (x, y, z). Refused, naming the file and line (std::invalid_argument): an empty
/// cell, a row with fewer or more values than the others, a ';'-separated line,
/// a value that is not a finite number, a file without targets.

#include <Eigen/Core>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace marl_ik {

/// How a target file is read; target_format() picks it from the extension.
enum class TargetFormat { Text, Json, Npy };

/// Npy for ".npy", Json for ".json" (any case), else Text.
TargetFormat target_format(const std::string& path);

/// A block of targets read from a file.
struct TargetRows {
  Eigen::MatrixXd targets;       ///< [m], shape N x dims (2 or 3)
  std::vector<long long> lines;  ///< 1-based line of each row (NPY: 0-based row index), size N
  std::string source;            ///< the file, as named in messages
  bool numbered_rows = false;    ///< true for NPY: `lines` holds row indices, not lines

  /// "SOURCE:LINE" of row i, or "SOURCE: row K" (NPY), for messages about that target.
  std::string where(Eigen::Index i) const;
};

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
  /// 2 or 3 once known (after the header or the first row), else 0.
  int dims() const;

  struct Impl;  // one per format (targets_file.cpp)

 private:
  std::unique_ptr<Impl> impl_;
};

/// Every target of the file at `path`, shape N x 2 or N x 3.
TargetRows read_targets(const std::string& path);
/// Every target of `text` read as `format`.
TargetRows parse_targets(const std::string& text, TargetFormat format, const std::string& source);

}  // namespace marl_ik

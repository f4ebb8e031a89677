#pragma once
/// \file errors.hpp
/// Exceptions of marl_ik. Invalid arguments throw std::invalid_argument; files
/// that cannot be read or parsed throw the types below.

#include <stdexcept>
#include <string>

namespace marl_ik {

/// A file named by the caller does not exist. Python sees FileNotFoundError.
class FileNotFoundError : public std::runtime_error {
 public:
  /// kind: what the file is, e.g. "URDF file"; the message is "<kind> not found: '<path>'".
  explicit FileNotFoundError(const std::string& path, const std::string& kind = "file")
      : std::runtime_error(kind + " not found: '" + path + "'"), path_(path) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// A path named by the caller as a file is a folder. Python sees IsADirectoryError.
class IsADirectoryError : public std::runtime_error {
 public:
  /// kind: what the file should be; the message is "<kind> '<path>' is a directory, not a file".
  explicit IsADirectoryError(const std::string& path, const std::string& kind = "file")
      : std::runtime_error(kind + " '" + path + "' is a directory, not a file"), path_(path) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// The system refused an operation on a file named by the caller (open, write, rename,
/// a missing folder, a directory where a file was meant): the message names the file and
/// gives the reason; error_number() is the errno. Python sees the OSError subclass of
/// that errno (FileNotFoundError, IsADirectoryError, PermissionError, InterruptedError, ...).
class FileError : public std::runtime_error {
 public:
  FileError(int error_number, const std::string& message) : std::runtime_error(message), errno_(error_number) {}
  int error_number() const { return errno_; }

 private:
  int errno_;
};

/// A tip measurement that came back non-finite (NaN or infinite) from an arm's fk: the
/// tracker lost the marker. An std::invalid_argument (its message as before); with
/// SolverConfig::sensor_noise > 0 solves retry it as a lost measurement (ForwardKinematics).
class LostMeasurement : public std::invalid_argument {
 public:
  explicit LostMeasurement(const std::string& what) : std::invalid_argument(what) {}
};

}  // namespace marl_ik

#pragma once
/// \file output_file.hpp
/// Writing a file named by the caller without destroying what is at its path: the
/// one output handling of `marl_ik sweep --out` and Solver::save.

#include <string>

namespace marl_ik {

/// Where an output goes, so that nothing is destroyed: a regular file or a new path
/// gets a temporary file beside it (created exclusively, O_EXCL, under an unpredictable
/// name, with the permissions of the file it replaces), renamed over it by commit(); a
/// failed or abandoned write removes it and leaves what was there. A symlink is followed
/// to its target (the link stays); devices (/dev/null), FIFOs and other special files are
/// written through, as the text comes. A process killed before commit() can leave its
/// temporary file (".NAME.tmp-XXXXXX" beside the output); nothing else.
///
/// Errors name the path as `what` says ("--out", "solver file"): std::invalid_argument
/// for an empty path or the path of `input`; FileError (errors.hpp) with the errno for
/// everything the system refuses (a folder, a missing or read-only folder, a failed write).
class OutputFile {
 public:
  /// Throws, as above, for a path that cannot be written: empty, a directory, in a missing
  /// or read-only folder, or the same file as `input` (st_dev and st_ino, through links;
  /// `input_what` names it, e.g. "--targets"). Writes nothing.
  static void check(const std::string& path, const std::string& what, const std::string& input = "",
                    const std::string& input_what = "");
  /// Checks (as check()) and opens.
  OutputFile(const std::string& path, const std::string& what, const std::string& input = "",
             const std::string& input_what = "");
  /// Removes the temporary file if commit() was not reached.
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  /// Writes all of `text` (retrying short writes and EINTR). Throws FileError naming the
  /// path with the system's reason ("File too large", "No space left on device", ...).
  void write(const std::string& text);
  /// Flushes to disk (regular files), closes and renames the temporary file into place.
  void commit();
  /// True if the output goes through a temporary file and a rename.
  bool atomic() const { return !temporary_.empty(); }

 private:
  [[noreturn]] void fail(int error, const std::string& doing) const;
  std::string path_;       // as given
  std::string what_;       // names it in messages
  std::string final_;      // where the rename goes (the link's target for a symlink)
  std::string temporary_;  // empty when written through
  int fd_ = -1;
  bool committed_ = false;
};

}  // namespace marl_ik

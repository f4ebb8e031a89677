// OutputFile (output_file.hpp): the output that never destroys what was at its path.

#include "marl_ik/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>

#include "marl_ik/errors.hpp"

namespace marl_ik {

namespace fs = std::filesystem;

namespace {

bool same_regular_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return S_ISREG(sa.st_mode) && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

/// The folder that will hold `file` (a new path or a regular file).
fs::path folder_of(const fs::path& file) { return file.parent_path().empty() ? fs::path(".") : file.parent_path(); }

/// A name beside `target` that nobody can guess: ".NAME.tmp-" and 16 random hex digits.
std::string temporary_name(const fs::path& target) {
  static thread_local std::mt19937_64 random(std::random_device{}() ^ (static_cast<uint64_t>(::getpid()) << 32));
  char suffix[17];
  std::snprintf(suffix, sizeof suffix, "%016llx", static_cast<unsigned long long>(random()));
  return (folder_of(target) / ("." + target.filename().string() + ".tmp-" + suffix)).string();
}

/// The permissions a file written at `final` gets: those of the file it replaces, else
/// 0666 less the umask.
mode_t mode_for(const std::string& final) {
  struct stat old {};
  if (::stat(final.c_str(), &old) == 0) return old.st_mode & 07777;
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

}  // namespace

void OutputFile::check(const std::string& path, const std::string& what, const std::string& input,
                       const std::string& input_what) {
  if (path.empty()) {
    throw std::invalid_argument(what + (what.rfind('-', 0) == 0 ? "" : " path") + " must not be empty");
  }
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);  // follows links
  if (fs::is_directory(status)) throw FileError(EISDIR, what + " '" + path + "' is a directory");
  if (!input.empty() && same_regular_file(path, input)) {
    throw std::invalid_argument(what + " '" + path + "' is the same file as " + input_what + " '" + input +
                                "': writing it would overwrite " + input_what);
  }
  if (fs::exists(status) && !fs::is_regular_file(status)) return;  // a device or FIFO: written through
  if (!fs::exists(status) && fs::is_symlink(fs::symlink_status(path, ec))) return;  // dangling: written through
  // A new file or a regular one (through a link: its target) is renamed into its folder.
  const fs::path folder = folder_of(fs::exists(status) ? fs::canonical(path, ec) : fs::path(path));
  if (!fs::is_directory(folder)) {
    throw FileError(ENOENT, what + " '" + path + "': folder '" + folder.string() + "' does not exist");
  }
  if (::access(folder.c_str(), W_OK) != 0) {
    throw FileError(EACCES, what + " '" + path + "': folder '" + folder.string() + "' is not writable");
  }
}

OutputFile::OutputFile(const std::string& path, const std::string& what, const std::string& input,
                       const std::string& input_what)
    : path_(path), what_(what), final_(path) {
  check(path, what, input, input_what);
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  const bool is_link = fs::is_symlink(fs::symlink_status(path, ec));
  const bool through = (fs::exists(status) && !fs::is_regular_file(status)) || (is_link && !fs::exists(status));
  if (through) {  // a device, FIFO or socket; or a dangling link, whose target the open creates
    do {
      fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    } while (fd_ < 0 && errno == EINTR);
    if (fd_ < 0) fail(errno, "opening it for writing");
    return;
  }
  if (is_link) final_ = fs::canonical(path).string();  // replace the link's target, keep the link
  const mode_t mode = mode_for(final_);
  // An unnamed file in the folder (O_TMPFILE): a process killed before commit() leaves
  // nothing. Where the file system has none, a named one, created exclusively.
  fd_ = ::open(folder_of(final_).c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, mode);
  if (fd_ < 0) {
    for (int tries = 0; fd_ < 0 && tries < 16; ++tries) {
      temporary_ = temporary_name(final_);
      fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
      if (fd_ < 0 && errno != EEXIST) break;
    }
    if (fd_ < 0) {
      const int error = errno;
      temporary_.clear();
      fail(error, "creating a temporary file beside it");
    }
  } else {
    temporary_ = "(unnamed)";
  }
  ::fchmod(fd_, mode);  // the umask applied to the open
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temporary_.empty() && temporary_ != "(unnamed)") ::unlink(temporary_.c_str());
}

void OutputFile::fail(int error, const std::string& doing) const {
  throw FileError(error, what_ + " '" + path_ + "': " + std::strerror(error) + " (" + doing + ")");
}

void OutputFile::write(const std::string& text) {
  if (fd_ < 0) throw std::logic_error(what_ + " '" + path_ + "' is closed");
  const char* data = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(errno, "writing");
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
}

void OutputFile::commit() {
  if (fd_ < 0) throw std::logic_error(what_ + " '" + path_ + "' is closed");
  if (!temporary_.empty() && ::fsync(fd_) != 0) fail(errno, "writing it to disk");
  if (temporary_ == "(unnamed)") {  // give the unnamed file a name beside the output, then rename it
    const std::string proc = "/proc/self/fd/" + std::to_string(fd_);
    for (int tries = 0; tries < 16; ++tries) {
      const std::string name = temporary_name(final_);
      // Through /proc; without /proc mounted, AT_EMPTY_PATH (which needs CAP_DAC_READ_SEARCH).
      if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, name.c_str(), AT_SYMLINK_FOLLOW) == 0 ||
          (errno == ENOENT && ::linkat(fd_, "", AT_FDCWD, name.c_str(), AT_EMPTY_PATH) == 0)) {
        temporary_ = name;
        break;
      }
      if (errno != EEXIST) fail(errno, "naming its temporary file");
    }
    if (temporary_ == "(unnamed)") fail(EEXIST, "naming its temporary file");
  }
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail(errno, "closing");
  if (!temporary_.empty() && ::rename(temporary_.c_str(), final_.c_str()) != 0) {
    fail(errno, "renaming '" + temporary_ + "' to '" + final_ + "'");
  }
  committed_ = true;
}

}  // namespace marl_ik

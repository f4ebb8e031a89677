// Tests of the solver file (Solver::save / load, solver.hpp): what save does to what is at
// its path (devices, FIFOs, links, modes, planted temporary names, a save killed midway),
// the reasons its errors give, load's size cap and its errors, and a callback that re-enters
// its solver during solve_sequence (issue 21, items 1, 2, 4, 5).

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "marl_ik/config.hpp"
#include "marl_ik/errors.hpp"
#include "marl_ik/models/function.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"

namespace {

namespace fs = std::filesystem;
using marl_ik::Robot;
using marl_ik::Solver;
using marl_ik::SolverConfig;
using marl_ik::testing::contains;
using marl_ik::testing::error_message;

fs::path fresh_folder(const std::string& name) {
  const fs::path folder = fs::path(::testing::TempDir()) / ("marl_ik_solver_file_" + name + "_" +
                                                            std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::set<std::string> names_in(const fs::path& folder) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(folder)) out.insert(e.path().filename().string());
  return out;
}

/// A small solver with some experience (a planar arm after a short sequence).
Solver trained_planar() {
  const Robot arm = Robot::planar(3, 1.0);
  Solver solver(arm, SolverConfig::for_robot(arm));
  Eigen::MatrixXd targets(2, 2);
  targets << 0.5, 0.3, 0.4, 0.4;
  solver.solve_sequence(targets, 0);
  return solver;
}

// --- item 1: save never destroys what is at its path --------------------------------------

TEST(SolverFileSave, ADeviceIsWrittenThroughAndStaysADevice) {
  // As root, save("/dev/null") used to replace the device with a regular file. Tested on a
  // null device node of our own, so that a failure cannot break the machine's /dev/null.
  const fs::path folder = fresh_folder("device");
  const fs::path node = folder / "null";
  if (::mknod(node.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) {
    GTEST_SKIP() << "cannot make a device node here (" << std::strerror(errno) << ")";
  }
  trained_planar().save(node.string());
  struct stat st {};
  ASSERT_EQ(::stat(node.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "the device was replaced";
  EXPECT_EQ(names_in(folder), std::set<std::string>{"null"});
  fs::remove_all(folder);
}

TEST(SolverFileSave, AFifoIsWrittenThroughToItsReader) {
  const fs::path folder = fresh_folder("fifo");
  const fs::path fifo = folder / "solver.pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // The reader opens first (non-blocking), and a keeper holds the write end until the save
  // is over, so that the reader ends even if the save never opened the FIFO.
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  const int keeper = ::open(fifo.c_str(), O_WRONLY);
  ASSERT_GE(keeper, 0);
  ::fcntl(reader, F_SETFL, ::fcntl(reader, F_GETFL) & ~O_NONBLOCK);
  auto received = std::async(std::launch::async, [reader] {
    std::string out;
    char buffer[65536];
    ssize_t n;
    while ((n = ::read(reader, buffer, sizeof buffer)) > 0) out.append(buffer, static_cast<std::size_t>(n));
    ::close(reader);
    return out;
  });
  const Solver solver = trained_planar();
  solver.save(fifo.string());
  ::close(keeper);
  EXPECT_EQ(received.get(), solver.to_json());
  struct stat st {};
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced";
  fs::remove_all(folder);
}

TEST(SolverFileSave, ASymlinkStaysALinkAndItsTargetGetsTheSolver) {
  const fs::path folder = fresh_folder("symlink");
  write_file(folder / "real.solver", "old\n");
  fs::create_symlink(folder / "real.solver", folder / "link.solver");
  const Solver solver = trained_planar();
  solver.save((folder / "link.solver").string());
  EXPECT_TRUE(fs::is_symlink(folder / "link.solver")) << "the link was replaced";
  EXPECT_EQ(read_file(folder / "real.solver"), solver.to_json());
  EXPECT_EQ(names_in(folder), (std::set<std::string>{"link.solver", "real.solver"}));
  fs::remove_all(folder);
}

TEST(SolverFileSave, TheReplacedFileKeepsItsPermissions) {
  const fs::path folder = fresh_folder("mode");
  const fs::path path = folder / "private.solver";
  write_file(path, "old\n");
  ASSERT_EQ(::chmod(path.c_str(), 0600), 0);
  trained_planar().save(path.string());
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u) << "a 0600 file became " << std::oct << (st.st_mode & 07777);
  fs::remove_all(folder);
}

TEST(SolverFileSave, SymlinksPlantedAtTemporaryNamesAreNeverFollowed) {
  // The temporary file used to be PATH.tmp-PID-N, opened without O_EXCL: a link planted at
  // that name made save overwrite the link's target and leave PATH a link to it.
  const fs::path folder = fresh_folder("planted");
  const fs::path victim = folder / "victim.txt";
  write_file(victim, "precious\n");
  const fs::path path = folder / "out.solver";
  for (int k = 0; k < 64; ++k) {
    fs::create_symlink(victim, path.string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(k));
  }
  const Solver solver = trained_planar();
  solver.save(path.string());
  EXPECT_EQ(read_file(victim), "precious\n");
  EXPECT_FALSE(fs::is_symlink(path));
  EXPECT_EQ(read_file(path), solver.to_json());
  EXPECT_EQ(names_in(folder).size(), 66u);  // the planted links, the victim, the solver: nothing else
  fs::remove_all(folder);
}

/// Runs `f` in a child process whose files may not grow beyond `bytes`; returns its wait status.
template <typename F>
int in_child_with_file_size_limit(rlim_t bytes, F&& f) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const rlimit limit{bytes, bytes};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    f();
    std::_Exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(SolverFileSave, ASaveKilledMidwayLeavesNoTemporaryFile) {
  // SIGXFSZ (RLIMIT_FSIZE) kills the child while it writes, as kill -9 would: nothing may be
  // left behind but the file that was there.
  const fs::path folder = fresh_folder("killed");
  const fs::path path = folder / "out.solver";
  write_file(path, "old\n");
  const Solver solver(Robot::baxter_left_arm(), SolverConfig::paper_baxter());
  ASSERT_GT(solver.to_json().size(), 4096u);
  const int status = in_child_with_file_size_limit(4096, [&] { solver.save(path.string()); });
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child was not killed (status " << status << ")";
  EXPECT_EQ(WTERMSIG(status), SIGXFSZ);
  EXPECT_EQ(names_in(folder), std::set<std::string>{"out.solver"});
  EXPECT_EQ(read_file(path), "old\n");
  fs::remove_all(folder);
}

TEST(SolverFileSave, AFailedWriteSaysWhyRemovesItsTemporaryFileAndLeavesTheOldFile) {
  const fs::path folder = fresh_folder("efbig");
  const fs::path path = folder / "out.solver";
  write_file(path, "old\n");
  const Solver solver(Robot::baxter_left_arm(), SolverConfig::paper_baxter());
  const std::string expected = "'" + path.string() + "': " + std::strerror(EFBIG);
  const int status = in_child_with_file_size_limit(4096, [&] {
    ::signal(SIGXFSZ, SIG_IGN);  // the write then fails with EFBIG
    try {
      solver.save(path.string());
    } catch (const std::runtime_error& e) {
      std::_Exit(std::string(e.what()).find(expected) != std::string::npos ? 0 : 3);
    }
    std::_Exit(4);
  });
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "3: the message lacks \"" << expected << "\", 4: nothing was thrown";
  EXPECT_EQ(names_in(folder), std::set<std::string>{"out.solver"});
  EXPECT_EQ(read_file(path), "old\n");
  fs::remove_all(folder);
}

// --- item 5: the reasons of failed saves and loads ------------------------------------------

TEST(SolverFileErrors, AFailedSaveGivesTheReason) {
  const Solver solver = trained_planar();
  EXPECT_EQ(error_message<std::invalid_argument>([&] { solver.save(""); }), "solver file path must not be empty");
  EXPECT_EQ(error_message<std::runtime_error>([&] { solver.save("/nonexistent-folder/x.solver"); }),
            "solver file '/nonexistent-folder/x.solver': folder '/nonexistent-folder' does not exist");
  const fs::path folder = fresh_folder("errors");
  EXPECT_EQ(error_message<std::runtime_error>([&] { solver.save(folder.string()); }),
            "solver file '" + folder.string() + "' is a directory");
  fs::remove_all(folder);
}

void on_signal(int) {}

TEST(SolverFileErrors, ALoadInterruptedBySignalSaysSoAndNotThatTheFileIsMissing) {
  // Loading a FIFO nobody writes to blocks in open(); a signal (Ctrl-C in Python) used to
  // end it with "solver file not found".
  const fs::path folder = fresh_folder("eintr");
  const fs::path fifo = folder / "solver.pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  struct sigaction action {};
  action.sa_handler = on_signal;  // no SA_RESTART, as Python installs its handlers
  struct sigaction previous {};
  ASSERT_EQ(::sigaction(SIGUSR1, &action, &previous), 0);
  std::promise<pthread_t> started;
  auto thread_id = started.get_future();
  auto message = std::async(std::launch::async, [&] {
    started.set_value(::pthread_self());
    try {
      Solver::load(fifo.string());
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  });
  const pthread_t loader = thread_id.get();
  std::string what;
  for (int k = 0; k < 200; ++k) {  // until the signal finds the thread blocked in open()
    ::pthread_kill(loader, SIGUSR1);
    if (message.wait_for(std::chrono::milliseconds(50)) == std::future_status::ready) break;
  }
  ASSERT_EQ(message.wait_for(std::chrono::seconds(5)), std::future_status::ready);
  what = message.get();
  ::sigaction(SIGUSR1, &previous, nullptr);
  EXPECT_FALSE(contains(what, "not found")) << what;
  EXPECT_TRUE(contains(what, std::strerror(EINTR))) << what;
  EXPECT_TRUE(contains(what, fifo.string())) << what;
  fs::remove_all(folder);
}

TEST(SolverFileErrors, NonUtf8GarbageGivesAMessageThatIsUtf8) {
  // Python decodes messages as UTF-8: raw bytes of the file in it were a UnicodeDecodeError.
  const std::string garbage = "\xff\xfe{garbage\x80";
  const std::string what = error_message<std::invalid_argument>([&] { Solver::from_json(garbage, "g.solver"); });
  EXPECT_TRUE(contains(what, "g.solver:1: invalid JSON")) << what;
  for (const char c : what) EXPECT_LT(static_cast<unsigned char>(c), 0x80u) << what;
  std::string key_text = trained_planar().to_json();
  key_text.replace(key_text.find("\"tilings\""), 9, "\"til\xe9ngs\"");
  const std::string key = error_message<std::invalid_argument>([&] { Solver::from_json(key_text, "k.solver"); });
  EXPECT_TRUE(contains(key, "til\\xe9ngs")) << key;
  for (const char c : key) EXPECT_LT(static_cast<unsigned char>(c), 0x80u) << key;
}

// --- item 4: load streams with a cap -------------------------------------------------------

TEST(SolverFileLoad, DevZeroIsRefusedNamingTheFile) {
  const std::string what = error_message<std::invalid_argument>([] { Solver::load("/dev/zero"); });
  EXPECT_TRUE(contains(what, "/dev/zero:1: invalid JSON: unexpected character '\\x00'")) << what;
}

TEST(SolverFileLoad, GarbageIsRefusedAfterItsFirstBytesNotAfterReadingItAll) {
  // load used to read the whole stream before parsing it: /dev/zero until memory ran out
  // (2 GB). A FIFO fed with zeros counts what the loader took before it gave up.
  const fs::path folder = fresh_folder("zeros");
  const fs::path fifo = folder / "zeros.pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ::signal(SIGPIPE, SIG_IGN);
  constexpr std::size_t kOffered = std::size_t{64} << 20;
  std::size_t written = 0;
  std::thread writer([&] {
    const int fd = ::open(fifo.c_str(), O_WRONLY);
    const std::string block(1 << 16, '\0');
    ssize_t n = 0;
    while (written < kOffered && (n = ::write(fd, block.data(), block.size())) > 0) written += static_cast<std::size_t>(n);
    ::close(fd);
  });
  const std::string what = error_message<std::invalid_argument>([&] { Solver::load(fifo.string()); });
  writer.join();
  EXPECT_TRUE(contains(what, fifo.string() + ":1: invalid JSON")) << what;
  EXPECT_LE(written, std::size_t{1} << 20) << "the loader read " << written << " bytes of zeros";
  fs::remove_all(folder);
}

TEST(SolverFileLoad, AFileLargerThanTheCapIsRefusedBeforeItIsRead) {
  const fs::path folder = fresh_folder("big");
  const fs::path path = folder / "big.solver";
  {
    std::ofstream out(path);
    out << "{\"format\": \"marl_ik_cpp.solver\", \"pad\": \"";
  }
  fs::resize_file(path, Solver::kMaxFileBytes + 1);  // sparse: takes no disk space
  const std::string what = error_message<std::invalid_argument>([&] { Solver::load(path.string()); });
  EXPECT_EQ(what, "solver file '" + path.string() + "' has " + std::to_string(Solver::kMaxFileBytes + 1) +
                      " bytes, more than the " + std::to_string(Solver::kMaxFileBytes) +
                      " allowed (Solver::kMaxFileBytes)");
  fs::remove_all(folder);
}

TEST(SolverFileLoad, AStreamLargerThanTheCapIsRefusedAtTheCap) {
  // A FIFO has no size: the cap ends the read (a valid JSON string that never ends).
  const fs::path folder = fresh_folder("stream");
  const fs::path fifo = folder / "endless.pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    const int fd = ::open(fifo.c_str(), O_WRONLY);
    const std::string head = "{\"format\":\"marl_ik_cpp.solver\",\"pad\":\"";
    (void)!::write(fd, head.data(), head.size());
    const std::string block(1 << 16, 'a');
    while (!stop && ::write(fd, block.data(), block.size()) > 0) {
    }
    ::close(fd);
  });
  ::signal(SIGPIPE, SIG_IGN);
  const std::string what = error_message<std::invalid_argument>([&] { Solver::load(fifo.string()); });
  stop = true;
  writer.join();
  EXPECT_EQ(what, "solver file '" + fifo.string() + "' has more than the " + std::to_string(Solver::kMaxFileBytes) +
                      " bytes allowed (Solver::kMaxFileBytes)");
  fs::remove_all(folder);
}

TEST(SolverFileLoad, ManySmallValuesAreRefusedBeforeTheyTakeMemory) {
  // "[[],[],...]" takes about 40 times its size as a parsed document.
  std::string text = "{\"format\":\"marl_ik_cpp.solver\",\"pad\":[";
  for (int i = 0; i < 2000000; ++i) text += "[],";
  text += "[]]}";
  const std::string what = error_message<std::invalid_argument>([&] { Solver::from_json(text, "small.solver"); });
  EXPECT_TRUE(contains(what, "small.solver:1: ")) << what;
  EXPECT_TRUE(contains(what, "bytes of memory per byte")) << what;
}

}  // namespace

// --- item 2: a callback that re-enters its own solver ----------------------------------------

TEST(SolverReentry, AnFkThatReadsItsSolverDuringSolveSequenceGetsRuntimeErrorNotADeadlock) {
  // solve_sequence holds the experience's mutex while it calls fk: a read of the same
  // solver from inside fk used to lock it again on the same thread and hang for ever.
  const Robot planar = Robot::planar(3, 1.0);
  Solver* solver = nullptr;
  std::vector<std::string> messages;
  int calls = 0;
  auto fk = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    if (solver != nullptr && ++calls == 5) {
      for (const auto& call : std::vector<std::function<void()>>{
               [&] { solver->experience(); }, [&] { solver->forget(); }, [&] { (void)solver->experience_json(); },
               [&] { Solver copy(*solver); }, [&] { solver->solve_sequence(Eigen::MatrixXd::Constant(1, 2, 0.3)); }}) {
        try {
          call();
          messages.push_back("returned");
        } catch (const std::runtime_error& e) {
          messages.push_back(e.what());
        }
      }
    }
    return planar.fk(q);
  };
  marl_ik::ArmDescription arm;
  arm.lower = planar.lower();
  arm.upper = planar.upper();
  arm.dims = 2;
  arm.origin = Eigen::Vector3d::Zero();
  arm.reach = 1.0;
  arm.name = "arm3";
  arm.joint_names = {"a", "b", "c"};
  const Robot robot = Robot::from_model(std::make_shared<marl_ik::FunctionModel>(3, fk, 2, "fk"), arm);
  Solver s(robot, SolverConfig::for_robot(robot));
  solver = &s;
  Eigen::MatrixXd targets(2, 2);
  targets << 0.5, 0.3, 0.4, 0.4;
  const auto results = s.solve_sequence(targets, 0);
  ASSERT_EQ(results.size(), 2u);
  const std::string busy = "the Solver of robot 'arm3' is busy: its solve_sequence is running, and this call (";
  ASSERT_EQ(messages.size(), 5u);
  EXPECT_EQ(messages[0], busy + "reads its experience) came from inside it");
  EXPECT_EQ(messages[1], busy + "forgets its experience) came from inside it");
  EXPECT_EQ(messages[2], busy + "reads its experience) came from inside it");
  EXPECT_EQ(messages[3], busy + "copies it) came from inside it");
  EXPECT_EQ(messages[4], busy + "runs solve_sequence) came from inside it");
  EXPECT_NO_THROW(s.experience());  // after the sequence: readable again
}

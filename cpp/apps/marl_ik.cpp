/// \file marl_ik.cpp
/// The `marl_ik` command-line program. All the work is in cli*.cpp (cli.hpp); this file
/// only turns exceptions into messages and exit codes:
///   0  success (also when a target is not reached: that is the status, not an error)
///   1  an unexpected internal error
///   2  a bad command line, bad values, or a missing or bad input file

#include <csignal>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli.hpp"

namespace {

constexpr int kExitSuccess = 0;
constexpr int kExitInternalError = 1;
constexpr int kExitBadInput = 2;

int report_bad_input(const std::exception& error, const std::vector<std::string>& args) {
  std::cerr << "marl_ik: error: " << error.what() << "\n" << marl_ik::cli::usage_hint(args) << "\n";
  return kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  std::signal(SIGPIPE, SIG_IGN);  // a closed pipe or FIFO on --out or stdout is a write error, not a silent death
  try {
    const marl_ik::cli::Options options = marl_ik::cli::parse_args(args);
    marl_ik::cli::run(options, std::cout, std::cerr);
    std::cout.flush();
    if (!std::cout) {
      std::cerr << "marl_ik: error: cannot write to standard output\n";
      return kExitInternalError;
    }
    return kExitSuccess;
  } catch (const std::invalid_argument& error) {  // UsageError, and the core's validation
    return report_bad_input(error, args);
  } catch (const std::runtime_error& error) {  // e.g. a missing or unparsable URDF file
    return report_bad_input(error, args);
  } catch (const std::exception& error) {
    std::cerr << "marl_ik: internal error: " << error.what() << "\n";
    return kExitInternalError;
  }
}

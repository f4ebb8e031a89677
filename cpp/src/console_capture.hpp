#pragma once
// Captures console_bridge output (urdfdom, kdl_parser) for the lifetime of the
// object: one capture at a time in the process (console_bridge has one global
// handler). Messages that an error message takes with take() are not logged;
// the others go to log_message() when the capture ends.

#include <memory>
#include <mutex>
#include <string>

namespace marl_ik::detail {

class ConsoleCapture {
 public:
  ConsoleCapture();
  ~ConsoleCapture();
  ConsoleCapture(const ConsoleCapture&) = delete;
  ConsoleCapture& operator=(const ConsoleCapture&) = delete;

  /// The warnings and errors captured so far, joined by "; ", and forgets them
  /// (they are then quoted by an exception instead of logged).
  std::string take();

  struct Handler;  // console_bridge::OutputHandler (console_capture.cpp)

 private:
  std::unique_lock<std::mutex> lock_;
  std::unique_ptr<Handler> handler_;
};

}  // namespace marl_ik::detail

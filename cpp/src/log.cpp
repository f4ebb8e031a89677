#include "marl_ik/log.hpp"

#include <console_bridge/console.h>

#include <mutex>
#include <utility>
#include <vector>

#include "console_capture.hpp"

namespace marl_ik {

namespace {

std::mutex& callback_mutex() {
  static std::mutex m;
  return m;
}

LogCallback& callback() {
  static LogCallback c;
  return c;
}

std::mutex& console_mutex() {
  static std::mutex m;
  return m;
}

LogLevel level_of(console_bridge::LogLevel level) {
  switch (level) {
    case console_bridge::CONSOLE_BRIDGE_LOG_DEBUG: return LogLevel::Debug;
    case console_bridge::CONSOLE_BRIDGE_LOG_INFO: return LogLevel::Info;
    case console_bridge::CONSOLE_BRIDGE_LOG_WARN: return LogLevel::Warning;
    default: return LogLevel::Error;
  }
}

}  // namespace

std::string to_string(LogLevel level) {
  switch (level) {
    case LogLevel::Debug: return "debug";
    case LogLevel::Info: return "info";
    case LogLevel::Warning: return "warning";
    case LogLevel::Error: return "error";
  }
  return "error";
}

LogCallback set_log_callback(LogCallback c) {
  std::lock_guard<std::mutex> lock(callback_mutex());
  std::swap(callback(), c);
  return c;
}

void log_message(LogLevel level, const std::string& message) {
  LogCallback c;
  {
    std::lock_guard<std::mutex> lock(callback_mutex());
    c = callback();
  }
  if (c) c(level, message);  // outside the lock: the callback may log or load a robot itself
}

namespace detail {

struct ConsoleCapture::Handler : console_bridge::OutputHandler {
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_INFO) return;  // urdfdom's debug chatter on every link
    std::string message = text;
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
    messages.emplace_back(level_of(level), std::move(message));
  }
  std::vector<std::pair<LogLevel, std::string>> messages;
};

ConsoleCapture::ConsoleCapture() : lock_(console_mutex()), handler_(std::make_unique<Handler>()) {
  console_bridge::useOutputHandler(handler_.get());
}

ConsoleCapture::~ConsoleCapture() {
  console_bridge::restorePreviousOutputHandler();
  lock_.unlock();
  for (const auto& [level, message] : handler_->messages) {
    try {
      log_message(level, message);
    } catch (...) {  // a destructor must not throw; a failing callback loses the message
    }
  }
}

std::string ConsoleCapture::take() {
  std::string out;
  for (const auto& [level, message] : handler_->messages) {
    if (level >= LogLevel::Warning) out += (out.empty() ? "" : "; ") + message;
  }
  handler_->messages.clear();
  return out;
}

}  // namespace detail

}  // namespace marl_ik

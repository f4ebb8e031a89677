#pragma once
/// \file log.hpp
/// Where the messages of the libraries below marl_ik go: urdfdom and kdl_parser
/// print console_bridge warnings while a URDF loads (e.g. "The root link ... has
/// an inertia specified in the URDF, but KDL does not support a root link with an
/// inertia"). marl_ik captures them during the whole load and hands them to one
/// callback; by default they are dropped. Python routes them to
/// logging.getLogger("marl_ik_cpp"); the command lines print them with --verbose.

#include <functional>
#include <string>

namespace marl_ik {

/// Severity of a library message.
enum class LogLevel { Debug, Info, Warning, Error };

/// "debug", "info", "warning" or "error".
std::string to_string(LogLevel level);

/// Receives one message (without a trailing newline). May be called from any
/// thread that loads a robot, one call at a time.
using LogCallback = std::function<void(LogLevel level, const std::string& message)>;

/// Installs `callback` (an empty one drops every message, the default) and returns the previous one.
LogCallback set_log_callback(LogCallback callback);

/// Hands a message to the installed callback (nothing happens without one).
void log_message(LogLevel level, const std::string& message);

}  // namespace marl_ik

#pragma once
// A small JSON reader and the writers of the project's JSON texts (robot specs,
// target files, results). Internal: the public formats are in robot_spec.hpp,
// targets_file.hpp and result_format.hpp.

#include <string>
#include <utility>
#include <vector>

namespace marl_ik::detail::json {

/// One parsed JSON value and the 1-based line it starts on.
struct Value {
  enum class Type { Null, Bool, Number, String, Array, Object };
  Type type = Type::Null;
  bool boolean = false;
  double number = 0.0;
  std::string string;
  std::vector<Value> array;
  std::vector<std::pair<std::string, Value>> object;  // in file order
  long long line = 1;

  /// The member `key` of an object, or nullptr.
  const Value* find(const std::string& key) const;
};

/// "null", "a number", "a string", ... for messages.
const char* type_name(Value::Type type);

/// Parses JSON text (RFC 8259; no NaN or Infinity, nesting at most 256 deep).
/// Throws std::invalid_argument "SOURCE:LINE: ...".
Value parse(const std::string& text, const std::string& source);

/// The shortest text that reads back as the same double ("0.1", "1e-05", "2.0"),
/// always with a '.' or an exponent so that it reads back as a float; "null" if not finite.
std::string number(double value);
/// A JSON string literal.
std::string quote(const std::string& text);

}  // namespace marl_ik::detail::json

#pragma once
// A small JSON parser, the one typed field reader of the project's JSON files
// (solver files, robot specs, target files) and the writers of its JSON texts.
// Internal: the public formats are in solver.hpp, robot_spec.hpp, targets_file.hpp
// and result_format.hpp.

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
/// Throws std::invalid_argument "SOURCE:LINE: invalid JSON: ...". With
/// max_memory_per_byte > 0, also when the parsed values would take more than that many
/// bytes of memory per byte of text (and more than 64 MiB): "[[],[],...]" takes about 40.
Value parse(const std::string& text, const std::string& source, double max_memory_per_byte = 0.0);

/// `text` with every byte that is a control character or not part of valid UTF-8 as
/// "\xNN", so that a message quoting a file is valid UTF-8 (Python decodes it).
std::string printable(const std::string& text);

/// Reads typed values out of a parsed document and names the document and the value
/// in every error: std::invalid_argument "SOURCE: WHAT must be a number, got a string",
/// or "SOURCE:LINE: ..." (the line of the value in question) when made with `lines`.
/// `what` names the value as the message should: "robot.lower", "\"n_joints\"", "targets[3]".
class Reader {
 public:
  explicit Reader(std::string source, bool lines = false) : source_(std::move(source)), lines_(lines) {}

  /// The document's name in messages (a file, "row 3 robot", ...).
  const std::string& source() const { return source_; }
  /// Throws "SOURCE: what".
  [[noreturn]] void fail(const std::string& what) const;
  /// Throws "SOURCE:LINE: what" (the line `at` starts on) with `lines`, else "SOURCE: what".
  [[noreturn]] void fail(const Value& at, const std::string& what) const;

  /// The member `name` of `object`; "missing \"NAME\"" if it has none.
  const Value& field(const Value& object, const std::string& name) const;
  /// A number: "WHAT must be a number, got TYPE".
  double number(const Value& v, const std::string& what) const;
  /// A whole number within int: as number(), then "WHAT must be an integer, got V".
  int integer(const Value& v, const std::string& what) const;
  /// A string: "WHAT must be a string, got TYPE".
  const std::string& string(const Value& v, const std::string& what) const;
  /// true or false: "WHAT must be true or false, got TYPE".
  bool boolean(const Value& v, const std::string& what) const;
  /// The items of a list: "WHAT must be EXPECTED, got TYPE".
  const std::vector<Value>& list(const Value& v, const std::string& what, const std::string& expected = "a list") const;
  /// A list of numbers, of `size` numbers unless size < 0: as list() and number(), then
  /// "WHAT must have SIZE numbers, got N".
  std::vector<double> numbers(const Value& v, const std::string& what, long long size = -1) const;
  /// A list of strings: "WHAT must be EXPECTED" for anything else (or an item that is not a string).
  std::vector<std::string> strings(const Value& v, const std::string& what,
                                   const std::string& expected = "a list of strings") const;

 private:
  std::string source_;
  bool lines_;
};

/// The shortest text that reads back as the same double ("0.1", "1e-05", "2.0"),
/// always with a '.' or an exponent so that it reads back as a float; "null" if not finite.
std::string number(double value);
/// A JSON string literal.
std::string quote(const std::string& text);

}  // namespace marl_ik::detail::json

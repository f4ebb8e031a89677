#include "json.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "validation.hpp"

namespace marl_ik::detail::json {

namespace {

constexpr int kMaxDepth = 256;
/// With a memory limit per byte: what any text may take [bytes], however short.
constexpr double kFreeParseBytes = 64.0 * 1024 * 1024;

/// The length of the valid UTF-8 sequence at text[i], or 0 (overlong forms, surrogates
/// and code points beyond U+10FFFF are not valid).
std::size_t utf8_length(const std::string& text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b = byte(i);
  std::size_t n = 0;
  unsigned long cp = 0;
  if (b >= 0xC2 && b <= 0xDF) {
    n = 2, cp = b & 0x1F;
  } else if (b >= 0xE0 && b <= 0xEF) {
    n = 3, cp = b & 0x0F;
  } else if (b >= 0xF0 && b <= 0xF4) {
    n = 4, cp = b & 0x07;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3F);
  }
  if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp < 0xE000)) {
    return 0;
  }
  return n;
}

class Parser {
 public:
  Parser(const std::string& text, const std::string& source, double max_memory_per_byte)
      : text_(text), source_(source) {
    if (max_memory_per_byte > 0.0) {
      max_values_ = static_cast<std::size_t>(
          std::max(kFreeParseBytes, max_memory_per_byte * static_cast<double>(text.size())) / sizeof(Value));
      memory_per_byte_ = max_memory_per_byte;
    }
  }

  Value document() {
    skip_space();
    Value v = value(0);
    skip_space();
    if (pos_ != text_.size()) fail("unexpected text after the JSON value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(source_ + ":" + std::to_string(line_) + ": invalid JSON: " + what);
  }

  bool at_end() const { return pos_ >= text_.size(); }
  char peek() const { return at_end() ? '\0' : text_[pos_]; }

  void skip_space() {
    while (!at_end()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        return;
      }
      ++pos_;
    }
  }

  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++pos_;
  }

  bool literal(const char* word) {
    const std::size_t n = std::strlen(word);
    if (text_.compare(pos_, n, word) != 0) return false;
    pos_ += n;
    return true;
  }

  Value value(int depth) {
    if (depth > kMaxDepth) fail("nested more than 256 deep");
    if (++values_ > max_values_) {
      std::ostringstream limit;
      limit << memory_per_byte_;
      fail("its values would take more than " + limit.str() + " bytes of memory per byte of text (" +
           std::to_string(values_) + " values in " + std::to_string(text_.size()) + " bytes)");
    }
    Value v;
    v.line = line_;
    const char c = peek();
    if (c == '{') {
      v.type = Value::Type::Object;
      ++pos_;
      skip_space();
      if (peek() == '}') {
        ++pos_;
        return v;
      }
      while (true) {
        skip_space();
        if (peek() != '"') fail("expected a string as the key of an object member");
        std::string key = string();
        skip_space();
        expect(':');
        skip_space();
        v.object.emplace_back(std::move(key), value(depth + 1));
        skip_space();
        if (peek() == ',') {
          ++pos_;
          continue;
        }
        expect('}');
        return v;
      }
    }
    if (c == '[') {
      v.type = Value::Type::Array;
      ++pos_;
      skip_space();
      if (peek() == ']') {
        ++pos_;
        return v;
      }
      while (true) {
        skip_space();
        v.array.push_back(value(depth + 1));
        skip_space();
        if (peek() == ',') {
          ++pos_;
          continue;
        }
        expect(']');
        return v;
      }
    }
    if (c == '"') {
      v.type = Value::Type::String;
      v.string = string();
      return v;
    }
    if (literal("true")) {
      v.type = Value::Type::Bool;
      v.boolean = true;
      return v;
    }
    if (literal("false")) {
      v.type = Value::Type::Bool;
      return v;
    }
    if (literal("null")) return v;
    if (c == '-' || (c >= '0' && c <= '9')) {
      v.type = Value::Type::Number;
      v.number = number_value();
      return v;
    }
    if (at_end()) fail("unexpected end of the text");
    fail("unexpected character '" + printable(std::string(1, c)) + "'");
  }

  double number_value() {
    const std::size_t start = pos_;
    if (peek() == '-') ++pos_;
    auto digits = [&] {
      const std::size_t from = pos_;
      while (!at_end() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      return pos_ - from;
    };
    if (peek() == '0') {
      ++pos_;
    } else if (digits() == 0) {
      fail("a number needs digits");
    }
    if (peek() == '.') {
      ++pos_;
      if (digits() == 0) fail("a number needs digits after '.'");
    }
    if (peek() == 'e' || peek() == 'E') {
      ++pos_;
      if (peek() == '+' || peek() == '-') ++pos_;
      if (digits() == 0) fail("a number needs digits in its exponent");
    }
    const std::string token = text_.substr(start, pos_ - start);
    errno = 0;
    const double v = std::strtod(token.c_str(), nullptr);
    if (errno == ERANGE && std::isinf(v)) fail("the number " + token + " is too large for a double");
    return v;
  }

  static void append_utf8(std::string& out, unsigned long cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  unsigned long hex4() {
    if (pos_ + 4 > text_.size()) fail("\\u needs 4 hex digits");
    unsigned long cp = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = text_[pos_++];
      cp <<= 4;
      if (h >= '0' && h <= '9') {
        cp |= static_cast<unsigned long>(h - '0');
      } else if (h >= 'a' && h <= 'f') {
        cp |= static_cast<unsigned long>(h - 'a' + 10);
      } else if (h >= 'A' && h <= 'F') {
        cp |= static_cast<unsigned long>(h - 'A' + 10);
      } else {
        fail("\\u needs 4 hex digits");
      }
    }
    return cp;
  }

  std::string string() {
    expect('"');
    std::string out;
    while (true) {
      if (at_end()) fail("unterminated string");
      const char c = text_[pos_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("a control character inside a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (at_end()) fail("unterminated string");
      const char e = text_[pos_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          unsigned long cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00 && text_.compare(pos_, 2, "\\u") == 0) {
            pos_ += 2;
            const unsigned long low = hex4();
            if (low < 0xDC00 || low >= 0xE000) fail("an unpaired surrogate in \\u escapes");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
          } else if (cp >= 0xD800 && cp < 0xE000) {
            fail("an unpaired surrogate in \\u escapes");
          }
          append_utf8(out, cp);
          break;
        }
        default: fail(std::string("unknown escape '\\") + e + "'");
      }
    }
  }

  const std::string& text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  long long line_ = 1;
  std::size_t values_ = 0;
  std::size_t max_values_ = static_cast<std::size_t>(-1);
  double memory_per_byte_ = 0.0;
};

}  // namespace

const Value* Value::find(const std::string& key) const {
  for (const auto& [k, v] : object) {
    if (k == key) return &v;
  }
  return nullptr;
}

const char* type_name(Value::Type type) {
  switch (type) {
    case Value::Type::Null: return "null";
    case Value::Type::Bool: return "a boolean";
    case Value::Type::Number: return "a number";
    case Value::Type::String: return "a string";
    case Value::Type::Array: return "a list";
    case Value::Type::Object: return "an object";
  }
  return "a value";
}

Value parse(const std::string& text, const std::string& source, double max_memory_per_byte) {
  return Parser(text, source, max_memory_per_byte).document();
}

std::string printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    if (b >= 0x20 && b < 0x7F) {
      out += text[i++];
      continue;
    }
    const std::size_t n = b >= 0x80 ? utf8_length(text, i) : 0;
    if (n > 0) {
      out.append(text, i, n);
      i += n;
      continue;
    }
    char escaped[5];
    std::snprintf(escaped, sizeof escaped, "\\x%02x", b);
    out += escaped;
    ++i;
  }
  return out;
}

// --------------------------------------------------------------------------- Reader

void Reader::fail(const std::string& what) const { detail::fail(source_, ": ", what); }

void Reader::fail(const Value& at, const std::string& what) const {
  if (lines_) detail::fail(source_, ":", at.line, ": ", what);
  fail(what);
}

const Value& Reader::field(const Value& object, const std::string& name) const {
  const Value* f = object.find(name);
  if (!f) fail(object, "missing \"" + name + "\"");
  return *f;
}

double Reader::number(const Value& v, const std::string& what) const {
  if (v.type != Value::Type::Number) fail(v, what + " must be a number, got " + type_name(v.type));
  return v.number;
}

int Reader::integer(const Value& v, const std::string& what) const {
  const double x = number(v, what);
  if (x != std::floor(x) || std::abs(x) > INT_MAX) {
    std::ostringstream text;
    text.precision(17);
    text << x;
    fail(v, what + " must be an integer, got " + text.str());
  }
  return static_cast<int>(x);
}

const std::string& Reader::string(const Value& v, const std::string& what) const {
  if (v.type != Value::Type::String) fail(v, what + " must be a string, got " + type_name(v.type));
  return v.string;
}

bool Reader::boolean(const Value& v, const std::string& what) const {
  if (v.type != Value::Type::Bool) fail(v, what + " must be true or false, got " + type_name(v.type));
  return v.boolean;
}

const std::vector<Value>& Reader::list(const Value& v, const std::string& what, const std::string& expected) const {
  if (v.type != Value::Type::Array) fail(v, what + " must be " + expected + ", got " + type_name(v.type));
  return v.array;
}

std::vector<double> Reader::numbers(const Value& v, const std::string& what, long long size) const {
  const std::vector<Value>& items = list(v, what);
  if (size >= 0 && static_cast<long long>(items.size()) != size) {
    fail(v, what + " must have " + std::to_string(size) + " numbers, got " + std::to_string(items.size()));
  }
  std::vector<double> out;
  out.reserve(items.size());
  for (const Value& item : items) out.push_back(number(item, what));
  return out;
}

std::vector<std::string> Reader::strings(const Value& v, const std::string& what, const std::string& expected) const {
  if (v.type != Value::Type::Array) fail(v, what + " must be " + expected);
  std::vector<std::string> out;
  for (const Value& item : v.array) {
    if (item.type != Value::Type::String) fail(item, what + " must be " + expected);
    out.push_back(item.string);
  }
  return out;
}

std::string number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  std::string out(buffer, result.ptr);
  if (out.find_first_of(".e") == std::string::npos) out += ".0";
  return out;
}

std::string quote(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(c));
      out += buffer;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace marl_ik::detail::json

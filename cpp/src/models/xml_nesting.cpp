// A non-recursive replay of TinyXML 2.6.2's parser (tinyxmlparser.cpp), which
// urdfdom uses, that tracks only where the parser is and how many elements are
// open. Each function below names the TinyXML function it follows. A null
// pointer means that TinyXML's parse fails there and stops; after that point
// nothing can get deeper, so the replay may stop too.

#include "xml_nesting.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <string>
#include <string_view>
#include <unordered_set>
#include <utility>
#include <vector>

namespace marl_ik::detail {

namespace {

enum class Encoding { Unknown, Utf8, Legacy };

/// The attribute names of one start tag, to find a repeated one: a short list
/// (no allocation for the few attributes of a real tag), a hash set beyond it.
class AttributeNames {
 public:
  /// False if `name` is there already.
  bool insert(std::string_view name) {
    if (many_.empty()) {
      if (std::find(few_.begin(), few_.begin() + n_few_, name) != few_.begin() + n_few_) return false;
      if (n_few_ < few_.size()) {
        few_[n_few_++] = name;
        return true;
      }
      many_.insert(few_.begin(), few_.end());
    }
    return many_.insert(name).second;
  }

 private:
  std::array<std::string_view, 16> few_;
  std::size_t n_few_ = 0;
  std::unordered_set<std::string_view> many_;
};

class TinyXmlReplay {
 public:
  TinyXmlReplay(const char* text, int limit) : text_(text), limit_(limit) {}

  int run() {
    document();
    return max_depth_;
  }

 private:
  // --- TiXmlBase helpers ---

  static bool is_white(char c) { return std::isspace(static_cast<unsigned char>(c)) || c == '\n' || c == '\r'; }
  static bool is_alpha(unsigned char c) { return c < 127 ? std::isalpha(c) != 0 : true; }
  static bool is_alnum(unsigned char c) { return c < 127 ? std::isalnum(c) != 0 : true; }
  int to_lower(int v) const {
    if (enc_ == Encoding::Utf8) return v < 128 ? std::tolower(v) : v;
    return std::tolower(v);
  }
  static int utf8_length(unsigned char lead) {  // TiXmlBase::utf8ByteTable
    if (lead < 0xc2) return 1;
    if (lead < 0xe0) return 2;
    if (lead < 0xf0) return 3;
    if (lead < 0xf5) return 4;
    return 1;
  }

  /// TiXmlBase::StringEqual: does p start with tag?
  bool starts_with(const char* p, const char* tag, bool ignore_case) const {
    if (!p || !*p) return false;
    for (; *tag; ++p, ++tag) {
      if (!*p) return false;
      if (ignore_case ? to_lower(*p) != to_lower(*tag) : *p != *tag) return false;
    }
    return true;
  }

  /// TiXmlBase::SkipWhiteSpace: null at the end of the text.
  const char* skip_white(const char* p) const {
    if (!p || !*p) return nullptr;
    if (enc_ == Encoding::Utf8) {
      while (*p) {
        const auto* u = reinterpret_cast<const unsigned char*>(p);
        if (u[0] == 0xef && ((u[1] == 0xbb && u[2] == 0xbf) || (u[1] == 0xbf && (u[2] == 0xbe || u[2] == 0xbf)))) {
          p += 3;
        } else if (is_white(*p)) {
          ++p;
        } else {
          break;
        }
      }
    } else {
      while (*p && is_white(*p)) ++p;
    }
    return p;
  }

  /// TiXmlBase::ReadName: the end of the name at p, or null if none starts there.
  static const char* read_name(const char* p) {
    if (!p || !*p || !(is_alpha(static_cast<unsigned char>(*p)) || *p == '_')) return nullptr;
    while (*p && (is_alnum(static_cast<unsigned char>(*p)) || *p == '_' || *p == '-' || *p == '.' || *p == ':')) ++p;
    return p;
  }

  /// TiXmlBase::GetEntity; appends the character it stands for to `value` if given.
  const char* entity(const char* p, std::string* value) const {
    if (p[1] == '#' && p[2]) {
      const bool hex = p[2] == 'x';
      if (hex && !p[3]) return nullptr;
      const char* q = std::strchr(p + (hex ? 3 : 2), ';');
      if (!q) return nullptr;
      unsigned long ucs = 0;
      unsigned mult = 1;
      for (const char* r = q - 1; *r != (hex ? 'x' : '#'); --r) {
        const auto c = static_cast<unsigned char>(*r);
        if (hex ? !std::isxdigit(c) : !std::isdigit(c)) return nullptr;
        ucs += mult * static_cast<unsigned>(std::isdigit(c) ? c - '0' : std::tolower(c) - 'a' + 10);
        mult *= hex ? 16 : 10;
      }
      // Only the declaration's encoding is read, before the encoding is known: one byte.
      if (value && enc_ != Encoding::Utf8) *value += static_cast<char>(ucs);
      return q + 1;
    }
    static const std::pair<const char*, char> kNamed[] = {
        {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
    for (const auto& [name, c] : kNamed) {
      const std::size_t n = std::strlen(name);
      if (std::strncmp(name, p, n) == 0) {
        if (value) *value += c;
        return p + n;
      }
    }
    if (value) *value += *p;
    return p + 1;
  }

  /// TiXmlBase::GetChar. TinyXML steps over a whole UTF-8 sequence at once, even over a
  /// NUL inside it (it then reads past the text); the replay stops there instead.
  const char* get_char(const char* p, std::string* value = nullptr) const {
    const int n = enc_ == Encoding::Utf8 ? utf8_length(static_cast<unsigned char>(*p)) : 1;
    if (n == 1 && *p == '&') return entity(p, value);
    for (int i = 1; i < n; ++i) {
      if (!p[i]) return nullptr;
    }
    if (value) value->append(p, static_cast<std::size_t>(n));
    return p + n;
  }

  /// TiXmlBase::ReadText up to and past `end`; `trim` is TinyXML's ignoreWhiteSpace.
  /// `value` (when given, trim false) receives the text read.
  const char* read_text(const char* p, const char* end, bool trim, std::string* value = nullptr) const {
    if (trim) p = skip_white(p);
    while (p && *p && !starts_with(p, end, false)) {
      p = (trim && is_white(*p)) ? p + 1 : get_char(p, value);
    }
    if (!p || !*p) return nullptr;  // TinyXML steps past the end of the text here
    return p + std::strlen(end);
  }

  // --- the node types ---

  /// TiXmlAttribute::Parse; `value` and `name` (when given) receive the attribute's value and name.
  const char* attribute(const char* p, std::string* value = nullptr, std::string_view* name = nullptr) const {
    p = skip_white(p);
    const char* start = p;
    p = read_name(p);
    if (!p || !*p) return nullptr;
    if (name) *name = std::string_view(start, static_cast<std::size_t>(p - start));
    p = skip_white(p);
    if (!p || *p != '=') return nullptr;
    p = skip_white(p + 1);
    if (!p) return nullptr;
    if (value) value->clear();
    if (*p == '\'' || *p == '"') {
      const char quote[2] = {*p, '\0'};
      return read_text(p + 1, quote, false, value);
    }
    while (*p && !is_white(*p) && *p != '/' && *p != '>') {
      if (*p == '\'' || *p == '"') return nullptr;
      if (value) *value += *p;
      ++p;
    }
    return p;
  }

  /// TiXmlDeclaration::Parse (p at "<?xml"); `encoding` receives its encoding attribute.
  const char* declaration(const char* p, std::string& encoding) const {
    p += 5;
    encoding.clear();
    while (p && *p) {
      if (*p == '>') return p + 1;
      p = skip_white(p);
      if (starts_with(p, "encoding", true)) {
        p = attribute(p, &encoding);
      } else if (starts_with(p, "version", true) || starts_with(p, "standalone", true)) {
        p = attribute(p);
      } else {
        while (p && *p && *p != '>' && !is_white(*p)) ++p;
      }
    }
    return nullptr;
  }

  /// How TiXmlDocument::Parse reads the rest after a first declaration naming `encoding`.
  Encoding declared(const std::string& encoding) const {
    if (encoding.empty() || starts_with(encoding.c_str(), "UTF-8", true) || starts_with(encoding.c_str(), "UTF8", true)) {
      return Encoding::Utf8;
    }
    return Encoding::Legacy;
  }

  /// TiXmlComment::Parse, TiXmlText::Parse of CDATA and TiXmlUnknown::Parse (p at '<').
  static const char* skip_to(const char* p, std::size_t start, const char* end) {
    const std::size_t n = std::strlen(end);
    for (p += start; *p; ++p) {
      if (std::strncmp(p, end, n) == 0) return p + n;
    }
    return nullptr;
  }

  /// TiXmlText::Parse of character data: up to the next '<'.
  const char* text(const char* p) const {
    p = read_text(p, "<", true);
    return p ? p - 1 : nullptr;
  }

  /// What TiXmlNode::Identify makes of the '<' at p, then that node's Parse, for every
  /// node but an element. Sets `element` instead when an element starts at p.
  const char* other_node(const char* p, bool& element, bool& was_declaration, std::string& encoding) const {
    element = was_declaration = false;
    if (starts_with(p, "<?xml", true)) {
      was_declaration = true;
      return declaration(p, encoding);
    }
    if (starts_with(p, "<!--", false)) return skip_to(p, 4, "-->");
    if (starts_with(p, "<![CDATA[", false)) return skip_to(p, 9, "]]>");
    if (starts_with(p, "<!", false)) return skip_to(p, 1, ">");
    if (is_alpha(static_cast<unsigned char>(p[1])) || p[1] == '_') {
      element = true;
      return p;
    }
    return skip_to(p, 1, ">");
  }

  // --- elements: TiXmlElement::Parse and ReadValue, with an explicit stack ---

  /// The start tag at p (TiXmlElement::Parse up to its '>' or "/>"). Returns the
  /// position after it; when content follows, the element's end tag name is pushed.
  const char* start_tag(const char* p) {
    max_depth_ = std::max(max_depth_, static_cast<int>(open_.size()) + 1);
    p = skip_white(p + 1);
    const char* name = p;
    p = read_name(p);
    if (!p || !*p) return nullptr;
    const std::pair<const char*, std::size_t> end_name{name, static_cast<std::size_t>(p - name)};
    AttributeNames attributes;
    while (p && *p) {
      p = skip_white(p);
      if (!p) return nullptr;
      if (*p == '/') return p[1] == '>' ? p + 2 : nullptr;
      if (*p == '>') {
        open_.push_back(end_name);
        return p + 1;
      }
      std::string_view attribute_name;
      p = attribute(p, nullptr, &attribute_name);
      if (p && !attributes.insert(attribute_name)) return nullptr;  // TinyXML fails on a repeated name
    }
    return nullptr;
  }

  /// The node whose '<' is at p: an element's start tag, or any other node. The first
  /// declaration at the document level sets the encoding of what follows.
  const char* node(const char* p) {
    bool element = false, was_declaration = false;
    std::string encoding;
    const bool document_level = open_.empty();
    p = other_node(p, element, was_declaration, encoding);
    if (element) return start_tag(p);
    if (was_declaration && document_level && enc_ == Encoding::Unknown) enc_ = declared(encoding);
    return p;
  }

  /// TiXmlDocument::Parse, with the content of every open element (ReadValue) inline.
  void document() {
    const char* p = text_;
    if (!*p) return;
    const auto* u = reinterpret_cast<const unsigned char*>(p);
    if (u[0] == 0xef && u[1] == 0xbb && u[2] == 0xbf) enc_ = Encoding::Utf8;
    p = skip_white(p);
    while (p && *p && max_depth_ <= limit_) {
      if (open_.empty()) {  // the document level: only nodes
        if (*p != '<') return;
        p = node(p);
      } else if (*p != '<') {  // inside the element on top of open_ (ReadValue's loop)
        p = text(p);
      } else if (starts_with(p, "</", false)) {
        const auto [name, length] = open_.back();
        if (std::strncmp(p + 2, name, length) != 0 || p[2 + length] != '>') return;
        open_.pop_back();
        p += length + 3;
      } else {
        p = node(p);
      }
      p = skip_white(p);
    }
  }

  const char* text_;
  int limit_;
  Encoding enc_ = Encoding::Unknown;
  int max_depth_ = 0;
  std::vector<std::pair<const char*, std::size_t>> open_;
};

}  // namespace

int xml_nesting_depth(const std::string& xml, int limit) {
  return std::min(TinyXmlReplay(xml.c_str(), limit).run(), limit + 1);
}

}  // namespace marl_ik::detail

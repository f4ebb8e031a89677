#include "marl_ik/targets_file.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <istream>
#include <sstream>
#include <stdexcept>

#include "marl_ik/errors.hpp"
#include "marl_ik/pose.hpp"
#include "json.hpp"
#include "validation.hpp"

namespace marl_ik {

namespace {

namespace fs = std::filesystem;
using detail::fail;

std::string lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string trim(const std::string& text) {
  const char* space = " \t\r\n\v\f";
  const std::string::size_type first = text.find_first_not_of(space);
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(space) - first + 1);
}

/// True if the whole of `cell` is a number strtod reads (finite or not).
bool read_number(const std::string& cell, double& value) {
  if (cell.empty()) return false;
  char* end = nullptr;
  errno = 0;
  value = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() + cell.size()) return false;
  if (errno == ERANGE && std::isinf(value)) value = std::copysign(INFINITY, value);  // "1e999": not finite
  return true;
}

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ",") + p;
  return out;
}

/// A target has 2 (x, y), 3 (x, y, z) or 7 (x, y, z, qw, qx, qy, qz) values.
bool is_target_size(long long n) { return n == 2 || n == 3 || n == kPoseColumns; }

/// The rotation of a 7-value row's quaternion, values[3..7), if it is a unit quaternion (pose.hpp,
/// within kQuaternionNormTolerance); else the message of rotation_from_quaternion after `where`.
Eigen::Matrix3d row_rotation(const double* values, const std::string& where) {
  try {
    return rotation_from_quaternion(Eigen::Map<const Eigen::Vector4d>(values + 3), "quaternion");
  } catch (const std::invalid_argument& e) {
    fail(where, e.what());
  }
}

void resize_rows(TargetRows& out, std::size_t rows, int dims) {
  out.targets.resize(static_cast<Eigen::Index>(rows), dims);
  out.lines.resize(rows);
}

}  // namespace

TargetFormat target_format(const std::string& path) {
  const std::string ext = lowercase(fs::path(path).extension().string());
  if (ext == ".npy") return TargetFormat::Npy;
  if (ext == ".json") return TargetFormat::Json;
  return TargetFormat::Text;
}

std::string TargetRows::where(Eigen::Index i) const {
  const long long at = lines.at(static_cast<std::size_t>(i));
  return numbered_rows ? source + ": row " + std::to_string(at) : source + ":" + std::to_string(at);
}

// --------------------------------------------------------------------------- formats

struct TargetFileReader::Impl {
  virtual ~Impl() = default;
  virtual bool next(std::size_t max_rows, TargetRows& out) = 0;
  int dims = 0;
  std::string source;
};

namespace {

/// CSV / TXT, one line at a time.
class TextReader : public TargetFileReader::Impl {
 public:
  TextReader(std::unique_ptr<std::istream> in, std::string src) : in_(std::move(in)) { source = std::move(src); }

  bool next(std::size_t max_rows, TargetRows& out) override {
    out.source = source;
    out.numbered_rows = false;
    std::vector<double> values;
    std::size_t n = 0;
    std::string line;
    while (n < max_rows && std::getline(*in_, line)) {
      ++line_;
      if (line_ == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 byte-order mark
      const std::string::size_type hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      const std::string text = trim(line);
      if (text.empty()) continue;
      const std::string where = source + ":" + std::to_string(line_);
      if (text.find(';') != std::string::npos) {
        fail(where, ": ';' does not separate values here; use commas or whitespace, got '", text, "'");
      }
      const std::vector<std::string> cells = split(text);
      if (!header_seen_ && rows_ == 0 && looks_like_header(cells, where)) {
        read_header(cells, where, text);
        continue;
      }
      read_row(cells, where, values);
      if (dims == kPoseColumns) row_rotation(values.data(), where + ": ");
      if (n == static_cast<std::size_t>(out.targets.rows()) || n == 0) {  // grow: max_rows may be huge
        const std::size_t capacity = n == 0 ? std::min<std::size_t>(max_rows, 1024) : std::min(max_rows, 2 * n);
        out.targets.conservativeResize(static_cast<Eigen::Index>(capacity), dims);
        out.lines.resize(capacity);
      }
      for (int j = 0; j < dims; ++j) out.targets(static_cast<Eigen::Index>(n), j) = values[static_cast<std::size_t>(j)];
      out.lines[n] = line_;
      ++n;
      ++rows_;
    }
    if (n == 0) {
      if (rows_ == 0) fail(source, header_seen_ ? ": no targets after the header" : ": no targets");
      resize_rows(out, 0, dims);
      return false;
    }
    out.targets.conservativeResize(static_cast<Eigen::Index>(n), dims);
    out.lines.resize(n);
    return true;
  }

 private:
  /// Cells separated by commas (each trimmed, empty ones kept) or else by whitespace.
  static std::vector<std::string> split(const std::string& text) {
    std::vector<std::string> cells;
    if (text.find(',') != std::string::npos) {
      std::string::size_type start = 0;
      while (true) {
        const std::string::size_type comma = text.find(',', start);
        cells.push_back(trim(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    } else {
      std::istringstream in(text);
      std::string cell;
      while (in >> cell) cells.push_back(cell);
    }
    return cells;
  }

  /// A first line of words is a header; one of numbers is data; a mix is an error.
  static bool looks_like_header(const std::vector<std::string>& cells, const std::string& where) {
    std::size_t numbers = 0;
    double ignored = 0.0;
    for (const auto& c : cells) numbers += read_number(c, ignored) ? 1 : 0;
    if (numbers == cells.size()) return false;
    if (numbers == 0) return true;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (cells[i].empty()) fail(where, ": value ", i + 1, " is empty");
      if (!read_number(cells[i], ignored)) fail(where, ": value ", i + 1, ": '", cells[i], "' is not a number");
    }
    return false;
  }

  void read_header(const std::vector<std::string>& cells, const std::string& where, const std::string& text) {
    std::vector<std::string> names;
    for (const auto& c : cells) names.push_back(lowercase(c));
    has_id_ = !names.empty() && names[0] == "id";
    if (has_id_) names.erase(names.begin());
    if (names == std::vector<std::string>{"x", "y"}) {
      dims = 2;
    } else if (names == std::vector<std::string>{"x", "y", "z"}) {
      dims = 3;
    } else if (names == std::vector<std::string>{"x", "y", "z", "qw", "qx", "qy", "qz"}) {
      dims = kPoseColumns;
    } else {
      fail(where, ": the header must be x,y or x,y,z or x,y,z,qw,qx,qy,qz (optionally after an id column), got '",
           text, "'");
    }
    columns_ = cells;
    header_seen_ = true;
  }

  std::string column(std::size_t i) const {
    return header_seen_ ? "column '" + columns_[i] + "'" : "value " + std::to_string(i + 1);
  }

  void read_row(const std::vector<std::string>& cells, const std::string& where, std::vector<double>& values) {
    const std::size_t first = has_id_ ? 1 : 0;
    if (header_seen_) {
      if (cells.size() != columns_.size()) {
        fail(where, ": expected ", columns_.size(), " values (", join(columns_), "), got ", cells.size());
      }
    } else if (rows_ == 0) {
      if (!is_target_size(static_cast<long long>(cells.size()))) {
        fail(where, ": a target has 2 (x,y), 3 (x,y,z) or 7 (x,y,z,qw,qx,qy,qz) values, got ", cells.size());
      }
      dims = static_cast<int>(cells.size());
      first_line_ = line_;
    } else if (cells.size() != static_cast<std::size_t>(dims)) {
      fail(where, ": expected ", dims, " values like line ", first_line_, ", got ", cells.size());
    }
    values.clear();
    for (std::size_t i = first; i < cells.size(); ++i) {
      if (cells[i].empty()) fail(where, ": ", column(i), " is empty");
      double v = 0.0;
      if (!read_number(cells[i], v)) fail(where, ": ", column(i), ": '", cells[i], "' is not a number");
      if (!std::isfinite(v)) fail(where, ": ", column(i), ": '", cells[i], "' is not a finite number");
      values.push_back(v);
    }
  }

  std::unique_ptr<std::istream> in_;
  long long line_ = 0;
  long long rows_ = 0;
  long long first_line_ = 0;
  bool header_seen_ = false;
  bool has_id_ = false;
  std::vector<std::string> columns_;
};

/// JSON, parsed whole: a list of targets or {"targets": [...]}.
class JsonReader : public TargetFileReader::Impl {
 public:
  JsonReader(const std::string& text, std::string src) {
    using detail::json::Value;
    source = std::move(src);
    const detail::json::Reader in(source, true);  // messages give the line of the value
    const Value doc = detail::json::parse(text, source);
    const Value* list = &doc;
    if (doc.type == Value::Type::Object) {
      list = doc.find("targets");
      if (!list) in.fail("a JSON object must hold a \"targets\" list");
    }
    const std::vector<Value>& targets = in.list(*list, "the targets");
    if (targets.empty()) in.fail("no targets");
    for (std::size_t i = 0; i < targets.size(); ++i) {
      const Value& t = targets[i];
      const std::string name = "targets[" + std::to_string(i) + "]";
      const std::vector<Value>& xyz = in.list(t, name, "a list [x, y], [x, y, z] or [x, y, z, qw, qx, qy, qz]");
      if (i == 0) {
        if (!is_target_size(static_cast<long long>(xyz.size()))) {
          in.fail(t, name + " has " + std::to_string(xyz.size()) +
                         " values; a target has 2 (x, y), 3 (x, y, z) or 7 (x, y, z, qw, qx, qy, qz)");
        }
        dims = static_cast<int>(xyz.size());
      } else if (xyz.size() != static_cast<std::size_t>(dims)) {
        in.fail(t, name + " has " + std::to_string(xyz.size()) + " values, targets[0] has " + std::to_string(dims));
      }
      for (std::size_t j = 0; j < xyz.size(); ++j) values_.push_back(in.number(xyz[j], name + "[" + std::to_string(j) + "]"));
      if (dims == kPoseColumns) {  // the message as in.fail(t, ...) writes it
        const std::string where = source + ":" + std::to_string(t.line) + ": " + name + ": ";
        row_rotation(&values_[values_.size() - kPoseColumns], where);
      }
      lines_.push_back(t.line);
    }
  }

  bool next(std::size_t max_rows, TargetRows& out) override {
    out.source = source;
    out.numbered_rows = false;
    const std::size_t n = std::min(max_rows, lines_.size() - next_);
    resize_rows(out, n, dims);
    for (std::size_t i = 0; i < n; ++i) {
      for (int j = 0; j < dims; ++j) {
        out.targets(static_cast<Eigen::Index>(i), j) = values_[(next_ + i) * static_cast<std::size_t>(dims) + j];
      }
      out.lines[i] = lines_[next_ + i];
    }
    next_ += n;
    return n > 0;
  }

 private:
  std::vector<double> values_;
  std::vector<long long> lines_;
  std::size_t next_ = 0;
};

/// NPY (format 1.0, 2.0 or 3.0): the header, then rows read block by block.
class NpyReader : public TargetFileReader::Impl {
 public:
  NpyReader(std::unique_ptr<std::istream> in, std::string src) : in_(std::move(in)) {
    source = std::move(src);
    char magic[8];
    if (!in_->read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0) {
      fail(source, ": not an NPY file (no \\x93NUMPY magic)");
    }
    const int major = static_cast<unsigned char>(magic[6]);
    std::uint32_t header_size = 0;
    unsigned char size_bytes[4] = {0, 0, 0, 0};
    const int n_size_bytes = major == 1 ? 2 : 4;
    if (major < 1 || major > 3) fail(source, ": NPY format version ", major, " is not supported");
    if (!in_->read(reinterpret_cast<char*>(size_bytes), n_size_bytes)) fail(source, ": truncated NPY header");
    for (int i = n_size_bytes - 1; i >= 0; --i) header_size = (header_size << 8) | size_bytes[i];
    if (header_size > (1u << 20)) fail(source, ": NPY header of ", header_size, " bytes is too long");
    std::string header(header_size, '\0');
    if (!in_->read(header.data(), header_size)) fail(source, ": truncated NPY header");
    parse_header(header);
  }

  bool next(std::size_t max_rows, TargetRows& out) override {
    out.source = source;
    out.numbered_rows = true;
    const std::size_t n = static_cast<std::size_t>(std::min<long long>(static_cast<long long>(max_rows), rows_ - next_));
    resize_rows(out, n, dims);
    const std::size_t row_bytes = static_cast<std::size_t>(dims) * item_size_;
    buffer_.resize(n * row_bytes);
    if (n > 0 && !in_->read(buffer_.data(), static_cast<std::streamsize>(buffer_.size()))) {
      fail(source, ": truncated: the header says ", rows_, " rows, the data ends within row ",
           next_ + in_->gcount() / static_cast<std::streamsize>(row_bytes));
    }
    double row[kPoseColumns];  // the values of one row, for its quaternion
    for (std::size_t i = 0; i < n; ++i) {
      for (int j = 0; j < dims; ++j) {
        const char* p = buffer_.data() + i * row_bytes + static_cast<std::size_t>(j) * item_size_;
        double v = 0.0;
        if (item_size_ == 8) {
          std::memcpy(&v, p, 8);
        } else {
          float f = 0.0f;
          std::memcpy(&f, p, 4);
          v = f;
        }
        if (!std::isfinite(v)) fail(source, ": row ", next_ + static_cast<long long>(i), ": value ", j, " is not finite");
        out.targets(static_cast<Eigen::Index>(i), j) = row[j] = v;
      }
      out.lines[i] = next_ + static_cast<long long>(i);
      if (dims == kPoseColumns) row_rotation(row, source + ": row " + std::to_string(out.lines[i]) + ": ");
    }
    next_ += static_cast<long long>(n);
    if (n == 0 && in_->peek() != std::char_traits<char>::eof()) {
      fail(source, ": more data than the header's shape (", rows_, ", ", dims, ")");
    }
    return n > 0;
  }

 private:
  /// The value text after 'key': in the header dict.
  std::string field(const std::string& header, const std::string& key) const {
    const std::string::size_type at = header.find("'" + key + "'");
    if (at == std::string::npos) fail(source, ": the NPY header has no '", key, "'");
    const std::string::size_type colon = header.find(':', at);
    if (colon == std::string::npos) fail(source, ": malformed NPY header");
    return trim(header.substr(colon + 1));
  }

  void parse_header(const std::string& header) {
    const std::string descr_text = field(header, "descr");
    if (descr_text.empty() || descr_text[0] != '\'') fail(source, ": malformed NPY dtype");
    const std::string descr = descr_text.substr(1, descr_text.find('\'', 1) - 1);
    if (descr == "<f8") {
      item_size_ = 8;
    } else if (descr == "<f4") {
      item_size_ = 4;
    } else {
      fail(source, ": dtype '", descr, "' is not float64 or float32 (little-endian '<f8' or '<f4')");
    }
    const std::string order = field(header, "fortran_order");
    if (order.rfind("True", 0) == 0) {
      fail(source, ": the array is in Fortran order; save a C-order array (numpy.ascontiguousarray)");
    }
    if (order.rfind("False", 0) != 0) fail(source, ": malformed NPY fortran_order");
    const std::string shape_text = field(header, "shape");
    const std::string::size_type close = shape_text.find(')');
    if (shape_text.empty() || shape_text[0] != '(' || close == std::string::npos) fail(source, ": malformed NPY shape");
    std::vector<long long> shape;
    std::stringstream items(shape_text.substr(1, close - 1));
    std::string item;
    while (std::getline(items, item, ',')) {
      item = trim(item);
      if (item.empty()) continue;
      char* end = nullptr;
      errno = 0;
      const long long v = std::strtoll(item.c_str(), &end, 10);
      if (end != item.c_str() + item.size() || errno == ERANGE || v < 0) fail(source, ": malformed NPY shape");
      shape.push_back(v);
    }
    if (shape.size() != 2 || !is_target_size(shape[1])) {
      std::string text;
      for (const long long s : shape) text += (text.empty() ? "" : ", ") + std::to_string(s);
      fail(source, ": the array must have shape (N, 2), (N, 3) or (N, 7), got (", text, shape.size() == 1 ? ",)" : ")");
    }
    if (shape[0] == 0) fail(source, ": no targets");
    rows_ = shape[0];
    dims = static_cast<int>(shape[1]);
  }

  std::unique_ptr<std::istream> in_;
  std::size_t item_size_ = 8;
  long long rows_ = 0;
  long long next_ = 0;
  std::vector<char> buffer_;
};

std::unique_ptr<TargetFileReader::Impl> make_reader(std::unique_ptr<std::istream> in, TargetFormat format,
                                                    const std::string& source) {
  switch (format) {
    case TargetFormat::Npy: return std::make_unique<NpyReader>(std::move(in), source);
    case TargetFormat::Json: {
      std::stringstream text;
      text << in->rdbuf();
      return std::make_unique<JsonReader>(text.str(), source);
    }
    case TargetFormat::Text: break;
  }
  return std::make_unique<TextReader>(std::move(in), source);
}

}  // namespace

// --------------------------------------------------------------------------- reader

TargetFileReader::TargetFileReader(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) fail("target file '", path, "' is a directory");
  auto in = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*in) {
    if (!fs::exists(path, ec)) throw FileNotFoundError(path, "target file");
    fail("target file '", path, "' cannot be read");
  }
  impl_ = make_reader(std::move(in), target_format(path), path);
}

TargetFileReader::TargetFileReader(const std::string& text, TargetFormat format, const std::string& source)
    : impl_(make_reader(std::make_unique<std::istringstream>(text, std::ios::binary), format, source)) {}

TargetFileReader::~TargetFileReader() = default;

bool TargetFileReader::next(std::size_t max_rows, TargetRows& out) {
  if (max_rows == 0) fail("max_rows must be >= 1, got 0");
  return impl_->next(max_rows, out);
}

int TargetFileReader::dims() const { return impl_->dims; }

namespace {

TargetRows read_all(TargetFileReader& reader) {
  TargetRows all, block;
  std::vector<double> values;  // row-major
  while (reader.next(4096, block)) {
    for (Eigen::Index i = 0; i < block.targets.rows(); ++i) {
      for (Eigen::Index j = 0; j < block.targets.cols(); ++j) values.push_back(block.targets(i, j));
    }
    all.lines.insert(all.lines.end(), block.lines.begin(), block.lines.end());
  }
  all.source = block.source;
  all.numbered_rows = block.numbered_rows;
  const int dims = reader.dims();
  all.targets.resize(static_cast<Eigen::Index>(all.lines.size()), dims);
  for (std::size_t i = 0; i < all.lines.size(); ++i) {
    for (int j = 0; j < dims; ++j) all.targets(static_cast<Eigen::Index>(i), j) = values[i * dims + j];
  }
  return all;
}

}  // namespace

std::vector<Target> targets_of_rows(const TargetRows& rows) {
  const Eigen::Index dims = rows.targets.cols();
  if (!is_target_size(dims)) fail(rows.source, ": targets have 2, 3 or 7 values, got ", dims);
  std::vector<Target> out(static_cast<std::size_t>(rows.targets.rows()));
  for (Eigen::Index i = 0; i < rows.targets.rows(); ++i) {
    Target& t = out[static_cast<std::size_t>(i)];
    t.position << rows.targets(i, 0), rows.targets(i, 1), dims == 2 ? 0.0 : rows.targets(i, 2);
    const Eigen::VectorXd values = rows.targets.row(i).transpose();
    if (dims == kPoseColumns) t.rotation = row_rotation(values.data(), rows.where(i) + ": ");
  }
  return out;
}

TargetRows read_targets(const std::string& path) {
  TargetFileReader reader(path);
  return read_all(reader);
}

TargetRows parse_targets(const std::string& text, TargetFormat format, const std::string& source) {
  TargetFileReader reader(text, format, source);
  return read_all(reader);
}

}  // namespace marl_ik

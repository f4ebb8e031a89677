#include "marl_ik/robot_spec.hpp"

#include "marl_ik/models/continuum.hpp"
#include "marl_ik/perturbation.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <variant>

#include "marl_ik/errors.hpp"
#include "json.hpp"
#include "validation.hpp"

namespace marl_ik {

namespace {

namespace fs = std::filesystem;
using detail::fail;

// --------------------------------------------------------------------------- the kinds

/// One JSON field of a kind: its name and the RobotSpec member it fills.
struct SpecField {
  const char* name;
  std::variant<int RobotSpec::*, double RobotSpec::*, std::string RobotSpec::*> member;
  bool required;        // false: the member's default when the field is missing
  bool spec = false;    // a string member holding a robot spec's JSON: a nested object in JSON
};

/// One kind of robot. `word` spells it on the command line ("" = not spelt, e.g. a
/// URDF path, recognised as a file); parse reads the ':'-separated fields after it.
struct RobotKind {
  const char* name;                      // "kind" in JSON
  std::vector<const char*> words;        // --robot spellings before the first ':'
  const char* syntax;                    // for messages and help
  const char* help;
  std::vector<SpecField> fields;         // JSON fields besides kind, locked, fingerprint
  void (*parse)(const std::string& text, const std::vector<std::string>& fields, const RobotArgs& args,
                RobotSpec& spec);
  Robot (*build)(const RobotSpec& spec);
};

long long parse_integer(const std::string& what, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long long v = text.empty() ? 0 : std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || v < INT_MIN || v > INT_MAX) {
    fail(what, " must be an integer, got '", text, "'");
  }
  return v;
}

double parse_number(const std::string& what, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double v = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) {
    fail(what, " must be a finite number, got '", text, "'");
  }
  return v;
}

void parse_planar(const std::string& text, const std::vector<std::string>& fields, const RobotArgs& args,
                  RobotSpec& spec) {
  if (fields.size() > 2) fail("robot '", text, "': a planar arm is planar[:N[:LENGTH]]");
  if (fields.size() >= 1) spec.n_joints = static_cast<int>(parse_integer("robot '" + text + "': N", fields[0]));
  if (fields.size() >= 2) spec.length = parse_number("robot '" + text + "': LENGTH", fields[1]);
  if (args.n_joints) {
    if (fields.size() >= 1) fail("n_joints (--joints) is given twice: by --joints and by '", text, "'");
    spec.n_joints = *args.n_joints;
  }
  if (args.length) {
    if (fields.size() >= 2) fail("length (--length) is given twice: by --length and by '", text, "'");
    spec.length = *args.length;
  }
}

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// continuum:PRESET, or continuum:NxLMM[:tendons] (N sections of L millimetres, bent by
/// (theta, phi), or driven by three tendon lengths each).
void parse_continuum(const std::string& text, const std::vector<std::string>& fields, const RobotArgs&,
                     RobotSpec& spec) {
  const std::string usage = "robot '" + text + "': a continuum arm is continuum:PRESET (" +
                            "stiff_flop, 2x40, 3x40) or continuum:NxLMM[:tendons]";
  if (fields.empty() || fields.size() > 2 || fields[0].empty()) fail(usage);
  const std::string& first = fields[0];
  const std::string::size_type x = first.find('x');
  const bool custom = fields.size() == 2 || (x != std::string::npos && ends_with(first, "mm"));
  if (!custom) {
    ContinuumParams::preset(first);  // throws naming the preset and listing the names
    spec.preset = first;
    return;
  }
  if (x == std::string::npos || !ends_with(first, "mm")) fail(usage);
  spec.kind = "continuum_params";
  spec.sections = static_cast<int>(parse_integer("robot '" + text + "': N", first.substr(0, x)));
  spec.section_length = 1e-3 * parse_number("robot '" + text + "': L", first.substr(x + 1, first.size() - x - 3));
  if (fields.size() == 2) {
    if (fields[1] != "tendons" && fields[1] != "bend") fail(usage);
    spec.actuation = fields[1];
  }
}

Robot continuum_from_spec(const RobotSpec& s) {
  ContinuumParams p;
  p.sections = s.sections;
  p.section_length = s.section_length;
  p.actuation = parse_continuum_actuation(s.actuation);
  p.bend_max = s.bend_max;
  p.tendon_radius = s.tendon_radius;
  p.stretch = s.stretch;
  return Robot::continuum(p);
}

/// perturbed:E:SEED:ROBOT, ROBOT any --robot text (with the other flags: base and tip links, ...).
void parse_perturbed(const std::string& text, const std::vector<std::string>& fields, const RobotArgs& args,
                     RobotSpec& spec) {
  if (fields.size() < 3 || fields[2].empty()) {
    fail("robot '", text, "': a perturbed arm is perturbed:E:SEED:ROBOT (e.g. perturbed:0.05:0:baxter)");
  }
  spec.perturbation = parse_number("robot '" + text + "': E", fields[0]);
  spec.seed = static_cast<int>(parse_integer("robot '" + text + "': SEED", fields[1]));
  RobotArgs nominal = args;
  nominal.locked.clear();  // the outer spec holds them
  nominal.robot = fields[2];
  for (std::size_t i = 3; i < fields.size(); ++i) nominal.robot += ":" + fields[i];
  spec.nominal = parse_robot_spec(nominal).to_json();
}

Robot perturbed_from_spec(const RobotSpec& s) {
  if (s.seed < 0) fail("robot spec: a perturbed arm's seed must be >= 0, got ", s.seed);
  return perturbed_robot(robot_spec_from_json(s.nominal, "robot spec: nominal").build(), s.perturbation,
                         static_cast<std::uint64_t>(s.seed));
}

void parse_no_fields(const std::string& text, const std::vector<std::string>& fields, const RobotArgs&,
                     RobotSpec&) {
  if (!fields.empty()) fail("robot '", text, "' takes no ':' fields");
}

const std::vector<RobotKind>& kinds() {
  static const std::vector<RobotKind> table = {
      {"planar", {"planar"}, "planar[:N[:LENGTH]]",
       "a planar arm of N joints (default 6) and LENGTH metres (default 1)",
       {{"n_joints", &RobotSpec::n_joints, false}, {"length", &RobotSpec::length, false}}, parse_planar,
       [](const RobotSpec& s) { return Robot::planar(s.n_joints, s.length); }},
      {"baxter_left_arm", {"baxter", "baxter_left_arm"}, "baxter", "the shipped Baxter left arm (left_w2 locked)",
       {}, parse_no_fields, [](const RobotSpec&) { return Robot::baxter_left_arm(); }},
      {"continuum", {"continuum"}, "continuum:PRESET",
       "a constant-curvature continuum arm: stiff_flop, 2x40, 3x40, or NxLMM[:tendons]",
       {{"preset", &RobotSpec::preset, true}}, parse_continuum,
       [](const RobotSpec& s) { return Robot::continuum(ContinuumParams::preset(s.preset)); }},
      {"continuum_params", {}, "", "a continuum arm by its parameters (Robot::continuum)",
       {{"sections", &RobotSpec::sections, false}, {"section_length", &RobotSpec::section_length, false},
        {"actuation", &RobotSpec::actuation, false}, {"bend_max", &RobotSpec::bend_max, false},
        {"tendon_radius", &RobotSpec::tendon_radius, false}, {"stretch", &RobotSpec::stretch, false}},
       nullptr, continuum_from_spec},
      {"perturbed", {"perturbed"}, "perturbed:E:SEED:ROBOT",
       "ROBOT with its geometry off by a relative error E, drawn from SEED (a 'true' arm; perturbation.hpp)",
       {{"nominal", &RobotSpec::nominal, true, true}, {"perturbation", &RobotSpec::perturbation, true},
        {"seed", &RobotSpec::seed, true}},
       parse_perturbed, perturbed_from_spec},
      {"urdf", {}, "PATH", "a URDF file; needs base_link and tip_link",
       {{"path", &RobotSpec::path, true}, {"base_link", &RobotSpec::base_link, true},
        {"tip_link", &RobotSpec::tip_link, true}},
       nullptr, [](const RobotSpec& s) { return Robot::from_urdf(s.path, s.base_link, s.tip_link); }},
      {"urdf_string", {}, "", "URDF text (from Python)",
       {{"xml", &RobotSpec::xml, true}, {"base_link", &RobotSpec::base_link, true},
        {"tip_link", &RobotSpec::tip_link, true}},
       nullptr, [](const RobotSpec& s) { return Robot::from_urdf_string(s.xml, s.base_link, s.tip_link); }},
  };
  return table;
}

const RobotKind* find_kind(const std::string& name) {
  for (const RobotKind& k : kinds()) {
    if (name == k.name) return &k;
  }
  return nullptr;
}

const RobotKind* find_word(const std::string& word) {
  for (const RobotKind& k : kinds()) {
    for (const char* w : k.words) {
      if (word == w) return &k;
    }
  }
  return nullptr;
}

std::string spellings() {
  std::string out;
  for (const RobotKind& k : kinds()) {
    if (!k.words.empty()) out += std::string(out.empty() ? "" : ", ") + k.syntax;
  }
  return out + " or a URDF file";
}

bool is_file_kind(const RobotSpec& spec) { return spec.kind == "urdf" || spec.kind == "urdf_string"; }

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}


}  // namespace

// --------------------------------------------------------------------------- parsing

RobotSpec parse_robot_spec(const RobotArgs& args) {
  const std::string& text = args.robot;
  if (text.empty()) fail("robot must be ", spellings(), ", got ''");
  RobotSpec spec;
  const std::string::size_type colon = text.find(':');
  const RobotKind* kind = find_word(text.substr(0, colon));
  if (kind) {
    spec.kind = kind->name;
    std::vector<std::string> fields;
    if (colon != std::string::npos) {
      std::stringstream rest(text.substr(colon + 1));
      std::string field;
      while (std::getline(rest, field, ':')) fields.push_back(field);
      if (text.back() == ':') fields.emplace_back();
    }
    kind->parse(text, fields, args, spec);
  } else {
    std::error_code ec;
    const fs::file_status status = fs::status(text, ec);
    if (fs::is_directory(status)) fail("robot '", text, "' is a directory, not a URDF file");
    if (!fs::exists(status)) {
      if (ends_with(text, ".urdf") || ends_with(text, ".xml") || text.find('/') != std::string::npos) {
        throw FileNotFoundError(text, "URDF file");
      }
      fail("robot must be ", spellings(), ", got '", text, "'");
    }
    spec.kind = "urdf";
    spec.path = fs::absolute(text).lexically_normal().string();
    if (args.base_link.empty() || args.tip_link.empty()) {
      fail("the URDF robot '", text, "' needs base_link and tip_link (--base-link LINK --tip-link LINK)");
    }
    spec.base_link = args.base_link;
    spec.tip_link = args.tip_link;
  }
  if (spec.kind == "perturbed") {  // its nominal spec took the other flags
    spec.locked = args.locked;
    return spec;
  }
  if (spec.kind != "planar") {
    if (args.n_joints) fail("n_joints (--joints) applies only to planar robots, not to '", text, "'");
    if (args.length) fail("length (--length) applies only to planar robots, not to '", text, "'");
  }
  if (!is_file_kind(spec)) {
    if (!args.base_link.empty()) fail("base_link (--base-link) applies only to URDF robots, not to '", text, "'");
    if (!args.tip_link.empty()) fail("tip_link (--tip-link) applies only to URDF robots, not to '", text, "'");
  }
  spec.locked = args.locked;
  return spec;
}

// --------------------------------------------------------------------------- JSON

std::string RobotSpec::to_json() const {
  const RobotKind* k = find_kind(kind);
  if (!k) fail("robot spec: unknown kind '", kind, "'; kinds: ", join(robot_kind_names()));
  std::string out = "{\"kind\":" + detail::json::quote(kind);
  for (const SpecField& f : k->fields) {
    out += ",\"" + std::string(f.name) + "\":";
    std::visit(
        [&](auto member) {
          const auto& v = this->*member;
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, int>) out += std::to_string(v);
          if constexpr (std::is_same_v<T, double>) out += detail::json::number(v);
          if constexpr (std::is_same_v<T, std::string>) out += f.spec ? v : detail::json::quote(v);
        },
        f.member);
  }
  if (!locked.empty()) {
    out += ",\"locked\":[";
    for (std::size_t i = 0; i < locked.size(); ++i) out += (i ? "," : "") + detail::json::quote(locked[i]);
    out += "]";
  }
  if (!fingerprint.empty()) out += ",\"fingerprint\":" + detail::json::quote(fingerprint);
  return out + "}";
}

namespace {

RobotSpec spec_from_value(const detail::json::Value& doc, const std::string& source) {
  using detail::json::Value;
  if (doc.type != Value::Type::Object) fail(source, " must be a JSON object, got ", detail::json::type_name(doc.type));
  const Value* kind_value = doc.find("kind");
  if (!kind_value || kind_value->type != Value::Type::String) fail(source, " needs \"kind\", a string");
  const detail::json::Reader in(source);
  const RobotKind* k = find_kind(kind_value->string);
  if (!k) in.fail("unknown kind '" + kind_value->string + "'; kinds: " + join(robot_kind_names()));
  RobotSpec spec;
  spec.kind = k->name;
  std::vector<std::string> known = {"kind"};
  for (const SpecField& f : k->fields) known.emplace_back(f.name);
  if (k->name == std::string("urdf")) known.emplace_back("fingerprint");
  known.emplace_back("locked");
  for (const auto& [key, value] : doc.object) {
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      in.fail("kind '" + spec.kind + "' has no field '" + key + "'; fields: " + join(known));
    }
  }
  for (const SpecField& f : k->fields) {
    const Value* v = doc.find(f.name);
    if (!v) {
      if (f.required) in.fail("kind '" + spec.kind + "' needs \"" + f.name + "\"");
      continue;
    }
    const std::string what = "\"" + std::string(f.name) + "\"";
    std::visit(
        [&](auto member) {
          auto& out = spec.*member;
          using T = std::decay_t<decltype(out)>;
          if constexpr (std::is_same_v<T, std::string>) {
            // a nested spec is kept as its canonical JSON
            out = f.spec ? spec_from_value(*v, source + ": " + what).to_json() : in.string(*v, what);
          } else if constexpr (std::is_same_v<T, int>) {
            out = in.integer(*v, what);
          } else {
            out = in.number(*v, what);
          }
        },
        f.member);
  }
  if (const Value* v = doc.find("locked")) spec.locked = in.strings(*v, "\"locked\"", "a list of joint names");
  if (const Value* v = doc.find("fingerprint")) spec.fingerprint = in.string(*v, "\"fingerprint\"");
  return spec;
}

}  // namespace

RobotSpec robot_spec_from_json(const std::string& text, const std::string& source) {
  return spec_from_value(detail::json::parse(text, source), source);
}

std::vector<std::string> robot_kind_names() {
  std::vector<std::string> names;
  for (const RobotKind& k : kinds()) names.emplace_back(k.name);
  return names;
}

std::string robot_spec_help() {
  std::string out;
  for (const RobotKind& k : kinds()) {
    if (k.syntax[0] == '\0') continue;
    std::string syntax = k.syntax;
    if (syntax.size() < 22) syntax.resize(22, ' ');
    out += "  " + syntax + " " + k.help + "\n";
  }
  return out;
}

// --------------------------------------------------------------------------- building

Robot RobotSpec::build() const {
  const RobotKind* k = find_kind(kind);
  if (!k) fail("robot spec: unknown kind '", kind, "'; kinds: ", join(robot_kind_names()));
  Robot robot = k->build(*this);
  if (!locked.empty()) {
    std::vector<std::string> all;  // the robot's own locks, then the requested ones
    for (int i = 0; i < robot.n_joints(); ++i) {
      if (robot.locked()[i]) all.push_back(robot.joint_names()[i]);
    }
    all.insert(all.end(), locked.begin(), locked.end());
    robot = robot.with_locked(all);
  }
  if (!fingerprint.empty() && robot.fingerprint() != fingerprint) {
    fail("the URDF file '", path, "' has changed since this robot spec was made (fingerprint ", fingerprint,
         ", now ", robot.fingerprint(), ")");
  }
  return robot;
}

RobotSpec RobotSpec::pinned() const {
  RobotSpec copy = *this;
  const Robot robot = build();
  if (kind == "urdf") copy.fingerprint = robot.fingerprint();
  if (kind == "perturbed") copy.nominal = robot_spec_from_json(nominal, "robot spec: nominal").pinned().to_json();
  return copy;
}

}  // namespace marl_ik

// SolverConfig: one Python property per field of SolverConfig::visit_fields.
// A property setter converts the value (TypeError naming the field for a wrong
// type; enum fields take their names as strings) and checks the field's own
// rule (ValueError); the rules between fields wait for validate() / Solver().

#include <pybind11/stl.h>

#include <array>
#include <sstream>
#include <type_traits>
#include <vector>

#include "convert.hpp"
#include "marl_ik/config.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik::bindings {

namespace {

std::string repr_of(const py::handle& v) { return py::repr(v).cast<std::string>(); }

[[noreturn]] void wrong_type(const char* field, const char* expected, const py::handle& v) {
  throw py::type_error(std::string(field) + " must be " + expected + ", got " + repr_of(v) + " (" +
                       py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>() + ")");
}

bool is_numpy_bool(const py::handle& v) {
  const std::string module = py::str(py::type::handle_of(v).attr("__module__"));
  const std::string name = py::str(py::type::handle_of(v).attr("__name__"));
  return module == "numpy" && (name == "bool_" || name == "bool");
}

bool is_string(const py::handle& v) { return py::isinstance<py::str>(v) || py::isinstance<py::bytes>(v); }

// --- Python value -> field type, naming the field in errors

void from_python(const char* field, const py::handle& v, int& out) {
  if (PyBool_Check(v.ptr()) || is_numpy_bool(v) || !PyIndex_Check(v.ptr())) wrong_type(field, "an integer", v);
  const auto index = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;  // beyond long long (2**63, -2**127): the same message as beyond int
  const long long value = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0 || value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max()) {
    throw py::value_error(std::string(field) + " must be an integer within 32 bits, got " + repr_of(v));
  }
  out = static_cast<int>(value);
}

void from_python(const char* field, const py::handle& v, double& out) {
  if (PyBool_Check(v.ptr()) || is_numpy_bool(v) || is_string(v) ||
      !(PyFloat_Check(v.ptr()) || PyIndex_Check(v.ptr()) || py::hasattr(v, "__float__"))) {
    wrong_type(field, "a number", v);
  }
  out = py::cast<double>(py::reinterpret_steal<py::object>(PyNumber_Float(v.ptr())));
}

void from_python(const char* field, const py::handle& v, bool& out) {
  if (!PyBool_Check(v.ptr()) && !is_numpy_bool(v)) wrong_type(field, "True or False", v);
  out = PyObject_IsTrue(v.ptr()) == 1;
}

std::vector<py::object> sequence_items(const char* field, const py::handle& v, const char* expected) {
  if (is_string(v) || !PySequence_Check(v.ptr())) {
    if (!py::isinstance<py::array>(v)) wrong_type(field, expected, v);
  }
  std::vector<py::object> items;
  for (const py::handle item : py::iter(v)) items.push_back(py::reinterpret_borrow<py::object>(item));
  return items;
}

void from_python(const char* field, const py::handle& v, std::array<int, 3>& out) {
  const auto items = sequence_items(field, v, "a sequence of 3 integers");
  if (items.size() != 3) {
    throw py::type_error(std::string(field) + " must be a sequence of 3 integers, got " + repr_of(v));
  }
  for (int i = 0; i < 3; ++i) {
    const std::string name = std::string(field) + "[" + std::to_string(i) + "]";
    from_python(name.c_str(), items[i], out[i]);
  }
}

void from_python(const char* field, const py::handle& v, std::vector<double>& out) {
  const auto items = sequence_items(field, v, "a sequence of numbers");
  out.clear();
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string name = std::string(field) + "[" + std::to_string(i) + "]";
    double x = 0.0;
    from_python(name.c_str(), items[i], x);
    out.push_back(x);
  }
}

template <typename E>
const char* enum_type_name() {
  if constexpr (std::is_same_v<E, TraceMode>) return "a TraceMode or its name";
  if constexpr (std::is_same_v<E, OffsetMode>) return "an OffsetMode or its name";
  if constexpr (std::is_same_v<E, SolveMode>) return "a SolverConfig.SolveMode or its name";
  return "a RangeMode or its name";
}

template <typename E, typename = std::enable_if_t<std::is_enum_v<E>>>
void from_python(const char* field, const py::handle& v, E& out) {
  if (py::isinstance<py::str>(v)) {
    try {
      if constexpr (std::is_same_v<E, TraceMode>) out = parse_trace_mode(v.cast<std::string>(), field);
      if constexpr (std::is_same_v<E, OffsetMode>) out = parse_offset_mode(v.cast<std::string>(), field);
      if constexpr (std::is_same_v<E, RangeMode>) out = parse_range_mode(v.cast<std::string>(), field);
      if constexpr (std::is_same_v<E, SolveMode>) out = parse_solve_mode(v.cast<std::string>(), field);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
    return;
  }
  try {
    out = v.cast<E>();
  } catch (const py::cast_error&) {
    wrong_type(field, enum_type_name<E>(), v);
  }
}

// --- field type -> plain Python value (to_dict: enums by name, tiles as a tuple)

py::object plain(int v) { return py::int_(v); }
py::object plain(double v) { return py::float_(v); }
py::object plain(bool v) { return py::bool_(v); }
py::object plain(const std::array<int, 3>& v) { return py::make_tuple(v[0], v[1], v[2]); }
py::object plain(const std::vector<double>& v) { return py::cast(v); }
template <typename E, typename = std::enable_if_t<std::is_enum_v<E>>>
py::object plain(E v) {
  return py::str(to_string(v));
}

/// Sets the named field from a Python value and checks its own rule. An unknown
/// name raises TypeError (an unexpected keyword) or, from a dict, ValueError.
void set_field(SolverConfig& c, const std::string& name, const py::handle& value, bool from_dict = false) {
  bool found = false;
  SolverConfig::visit_fields([&](const auto& f) {
    if (found || name != f.name) return;
    found = true;
    auto v = c.*(f.member);
    from_python(f.name, value, v);
    rule::check(f.name, v, f.rule);
    c.*(f.member) = v;
  });
  if (!found) {
    std::string names;
    for (const auto& n : config_field_names()) names += (names.empty() ? "" : ", ") + n;
    const std::string message = "SolverConfig has no field '" + name + "'; fields: " + names;
    if (from_dict) throw py::value_error(message);
    throw py::type_error(message);
  }
}

/// A copy of `base` with the given fields set (each checked on its own), then validated once.
SolverConfig config_with(SolverConfig base, const py::dict& fields, bool from_dict = false) {
  for (const auto& [key, value] : fields) set_field(base, py::str(key), value, from_dict);
  base.validate();
  return base;
}

py::dict to_dict(const SolverConfig& c) {
  py::dict d;
  SolverConfig::visit_fields([&](const auto& f) { d[f.name] = plain(c.*(f.member)); });
  return d;
}

SolverConfig from_dict(const py::dict& d) { return config_with(SolverConfig{}, d, true); }

std::string repr(const SolverConfig& c) {
  std::string out = "SolverConfig(";
  bool first = true;
  SolverConfig::visit_fields([&](const auto& f) {
    py::object v = plain(c.*(f.member));
    out += (first ? "" : ", ") + std::string(f.name) + "=" + repr_of(v);
    first = false;
  });
  return out + ")";
}

}  // namespace

void bind_config(py::module_& m) {
  py::class_<SolverConfig> cls(m, "SolverConfig",
                               "Every parameter of a solve. Setting a field checks its own rule at once; the "
                               "rules between fields (r_min < r_max) are checked by validate() and Solver().");
  // Nested in SolverConfig, the one class whose field takes it.
  py::enum_<SolveMode>(cls, "SolveMode", "Which pipeline a solve runs (the field mode).")
      .value("paper", SolveMode::Paper, "the paper's single learning stage, whatever the target radius")
      .value("precise", SolveMode::Precise, "the precise pipeline (learners approach, model-free finish), any radius")
      .value("auto", SolveMode::Auto, "the precise pipeline when target_radius < refine_below, else the paper's");
  cls.def(py::init([](const py::kwargs& kwargs) { return config_with(SolverConfig{}, kwargs); }),
          "SolverConfig(**fields): the defaults are Table 1 of the paper; keywords set fields (in any order).")
      .def_static("paper_planar", &SolverConfig::paper_planar, "Table 1 of the paper: the planar 6-DOF arm.")
      .def_static("paper_baxter", &SolverConfig::paper_baxter, "Table 3 of the paper: the Baxter left arm.")
      .def_static("for_robot", &SolverConfig::for_robot, py::arg("robot"),
                  "The default config for any robot (the paper presets for its two arms).")
      .def_static("field_names", &config_field_names, "The declared field names, in order.")
      .def("validate", &SolverConfig::validate,
           "Raise ValueError naming the first field out of range, or the first rule between fields broken.")
      .def("to_dict", &to_dict, "All fields as a dict of plain Python values (enums by name).")
      .def("to_json", [](const SolverConfig& c) { return to_json(c); }, "All fields as one JSON object.")
      .def_static("from_dict", &from_dict, py::arg("fields"),
                  "The config of to_dict() (missing fields keep the defaults; enum fields may be names).")
      .def("set_from_text", &set_config_field, py::arg("name"), py::arg("text"),
           "Set one field from text as the command lines' --set NAME=TEXT do ('0.05', '40,24,1', 'replacing').")
      .def("replace", [](const SolverConfig& c, const py::kwargs& kwargs) { return config_with(c, kwargs); },
           "A copy with the given fields changed (validated once, in any order).")
      .def("__copy__", [](const SolverConfig& c) { return c; })
      .def("__deepcopy__", [](const SolverConfig& c, const py::dict&) { return c; }, py::arg("memo"))
      .def("__eq__", [](const SolverConfig& a, const SolverConfig& b) { return to_json(a) == to_json(b); })
      .def(py::pickle([](const SolverConfig& c) { return to_dict(c); },
                      [](const py::dict& d) { return from_dict(d); }))
      .def("__repr__", &repr);
  cls.attr("__hash__") = py::none();

  SolverConfig::visit_fields([&](const auto& f) {
    using T = std::remove_reference_t<decltype(std::declval<SolverConfig&>().*(f.member))>;
    const auto member = f.member;
    const char* name = f.name;
    cls.def_property(
        name, [member](const SolverConfig& c) -> T { return c.*member; },
        [name](SolverConfig& c, const py::object& value) { set_field(c, name, value); }, f.doc);
  });
}

}  // namespace marl_ik::bindings

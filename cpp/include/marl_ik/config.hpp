#pragma once
/// \file config.hpp
/// Every parameter of a solve, with the paper's presets. See docs/algorithm.md
/// for the reading of the paper behind each field.
///
/// The fields are declared once, in SolverConfig::visit_fields: their names,
/// rules and docs. Validation, to_json / from text (the CLIs' --set), the Python
/// properties, to_dict / from_dict and the .pyi stub all come from that table,
/// so a new field takes one declaration (and its line in docs/algorithm.md).

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "marl_ik/agent.hpp"
#include "marl_ik/tile_coder.hpp"

namespace marl_ik {

class Robot;

/// Where the tile coder's spherical ranges come from.
enum class RangeMode {
  Given,     ///< r_min..r_max and theta_min..theta_max below, as the paper enters them by hand
  Estimate,  ///< sampled from the robot's forward kinematics (SphericalRanges::estimate)
};

/// Which pipeline a solve runs (docs/algorithm.md, "Precision").
enum class SolveMode {
  Paper,    ///< the paper's single learning stage, whatever the target radius
  Precise,  ///< the precise pipeline (the model-free controller; precise_learners: the learners first), whatever the radius
  Auto,     ///< the precise pipeline when target_radius < refine_below, else the paper's stage
};

/// The rule on one field's value alone; checked when the field is set and by validate().
namespace rule {
struct Any {};                                 ///< every value of the type
struct AtLeast { long long min; long long max = 2147483647; };  ///< an integer in [min, max]
struct EachAtLeast { int min; };               ///< every entry of an integer array >= min
struct Interval {                              ///< a finite number in an interval
  double lo, hi;
  bool lo_open, hi_open;
};
struct Positive {};                            ///< a finite number > 0
struct AtLeastNumber { double min; const char* why; };  ///< a finite number > 0 and >= min; why: the reason
struct NonNegative { const char* zero_means; };  ///< a finite number >= 0; zero_means: e.g. "no limit"
struct Increments {};                          ///< a non-empty list of finite, distinct numbers
}  // namespace rule

struct SolverConfig;

/// One declared field: its name (Python, --set, JSON), where it lives, its rule and its doc.
template <typename T, typename Rule>
struct Field {
  const char* name;
  T SolverConfig::*member;
  Rule rule;
  const char* doc;
};

/// Solver parameters. Plain fields with defaults; validate() names the first bad one.
struct SolverConfig {
  // --- state: tile coding (section II A) ---
  int tilings = 4;                           ///< T, number of offset tilings
  std::array<int, 3> tiles = {40, 24, 1};    ///< tiles per tiling in (R, phi, theta)
  OffsetMode offsets = OffsetMode::Uniform;  ///< tiling displacement
  RangeMode ranges = RangeMode::Given;       ///< where the spherical ranges come from
  double r_min = 0.0;                        ///< [m], RangeMode::Given
  double r_max = 1.0;                        ///< [m], RangeMode::Given
  double theta_min = 0.0;                    ///< [rad], RangeMode::Given
  double theta_max = M_PI;                   ///< [rad], RangeMode::Given

  // --- learning: Sarsa(lambda) (eqs. 3-5) ---
  double alpha = 0.16;    ///< step size per active feature (not divided by T)
  double epsilon = 0.1;   ///< initial exploration rate
  double lambda = 0.9;    ///< trace decay
  double gamma = 1.0;     ///< discount
  TraceMode trace_mode = TraceMode::Replacing;
  double trace_cutoff = 0.01;  ///< traces below this are dropped

  // --- actions ---
  std::vector<double> actions = {-0.087, -0.0349, -0.0175, 0.0, 0.0175, 0.0349, 0.087};  ///< joint increments [rad]

  // --- budget ---
  int episodes = 300;  ///< episodes per target
  int steps = 100;     ///< actions per episode

  // --- reward (section II B) ---
  double target_radius = 0.008;   ///< [m]
  double reward_quantum = 0.001;  ///< [m]

  // --- reward-guided mechanism (section II C, Table 2) ---
  bool reward_guided = true;  ///< start episodes from the best configuration, halve epsilon on each improvement
  int greedy_after = 3;       ///< K: epsilon = 0 once the goal has been reached K times
  bool stop_on_convergence = true;  ///< stop at the first greedy episode that reaches the goal

  // --- beyond the paper ---
  int attempts = 1;  ///< fresh learners (new seeds) tried in turn until one reaches the goal; 1 = the paper

  // --- precision (beyond the paper; docs/algorithm.md, "Precision") ---
  SolveMode mode = SolveMode::Auto;   ///< which pipeline runs: paper, precise, or auto (by refine_below)
  double refine_below = 0.008;        ///< [m] mode auto: a target_radius below this runs the precise pipeline
  double handover_radius = 0.2;       ///< [m] precise_learners: the learners' goal before the controller takes over
  int approach_steps = 10;            ///< precise_learners: actions per episode while approaching the handover radius
  int approach_episodes = 100;        ///< precise_learners: episodes of the approach at most
  double approach_action_scale = 4.0; ///< precise_learners: multiplies `actions` while approaching
  bool keep_learners = true;          ///< solve_sequence: the learners' weights carry over between targets
  bool precise_learners = false;      ///< precise solves: the learners approach the handover radius first
  int max_evaluations = 3000;         ///< FK evaluations of one precise solve at most (0 = no limit)
  double trust_radius = 0.25;         ///< largest |dq / unit|_2 of one controller step (unit: min(1, range))
  double controller_probe = 1e-3;     ///< probe motion of the controller, as a fraction of a joint's unit
  int controller_patience = 3;        ///< controller steps without a 0.1 % gain before it re-probes or restarts
  bool controller_restarts = true;    ///< the controller restarts from other poses when it stalls
  bool memory = true;                 ///< solve_sequence starts from the remembered observation nearest the target
  bool surrogate = true;              ///< solve_sequence fits a forward model to its observations (arm classes, surrogate.hpp)
  int memory_capacity = 200000;       ///< observations solve_sequence remembers at most (the oldest are forgotten)
  /// The smallest target_radius [m]: 1e-12 (a picometre; double-precision FK of an arm of
  /// metres resolves about 1e-15 m, and a radius of 1e-200 used to end every solve diverged).
  static constexpr double kMinTargetRadius = 1e-12;
  static constexpr const char* kMinTargetRadiusWhy = "a smaller radius is below what FK in double precision resolves";
  /// The largest memory_capacity: 500,000 observations (about 175 MB of memory for Baxter,
  /// 500 bytes each in a solver file: 250 MB, within Solver::kMaxFileBytes).
  static constexpr int kMaxMemoryCapacity = 500000;

  // --- oriented targets (poses and tool directions; task.hpp) ---
  double orientation_tolerance = 0.5 * M_PI / 180.0;  ///< [rad] largest orientation error a reached pose may have
  /// [m/rad] how much a radian of orientation error weighs against a metre: about a quarter
  /// of the reach (for_robot: 0.25 x reach for continuum and function arms; docs/pose.md).
  double orientation_scale = 0.3;

  // --- sensing (docs/sensing.md) ---
  /// [m] standard deviation of the tip measurement per coordinate; 0 = exact (the default:
  /// every result as without sensing). Above 0 a reached pose is confirmed by repeated
  /// observations, the controller probes above the noise and pools secants, and a NaN from
  /// fk is a lost measurement (retried and counted) rather than an error.
  double sensor_noise = 0.0;
  double confidence = 0.95;    ///< sensor_noise > 0: a confirmation's confidence (a solve's: >= 1 - 2.5 (1 - it))
  int max_confirmations = 64;  ///< sensor_noise > 0: observations of one pose at most to decide whether it is reached
  double drift_check = 0.0;    ///< [m] solve_sequence: a remembered tip this far from its re-observation is stale (0: 6 x sensor_noise + 10 um)

  // --- safety ---
  double divergence_limit = 1e9;  ///< |TD error| above this (or non-finite) ends the solve as Diverged
  double max_seconds = 0.0;       ///< wall-time budget per solve [s]; 0 = none (status TimeLimit)

  /// Calls v(Field{...}) once per field, in declaration order: the one table of fields.
  template <typename Visitor>
  static void visit_fields(Visitor&& v) {
    using namespace rule;
    using C = SolverConfig;
    v(Field<int, AtLeast>{"tilings", &C::tilings, {1}, "T, number of offset tilings (>= 1)."});
    v(Field<std::array<int, 3>, EachAtLeast>{"tiles", &C::tiles, {1},
                                             "Tiles per tiling in (R, phi, theta), each >= 1."});
    v(Field<OffsetMode, Any>{"offsets", &C::offsets, {}, "Tiling displacement: uniform or asymmetric."});
    v(Field<RangeMode, Any>{"ranges", &C::ranges, {},
                            "Spherical ranges: given (r_min..theta_max) or estimate (from FK samples)."});
    v(Field<double, NonNegative>{"r_min", &C::r_min, {nullptr}, "[m] lower R of the tilings (ranges = given)."});
    v(Field<double, Positive>{"r_max", &C::r_max, {}, "[m] upper R of the tilings (ranges = given), > r_min."});
    v(Field<double, Interval>{"theta_min", &C::theta_min, {0.0, M_PI, false, false},
                              "[rad] lower zenith angle (ranges = given)."});
    v(Field<double, Interval>{"theta_max", &C::theta_max, {0.0, M_PI, false, false},
                              "[rad] upper zenith angle (ranges = given), > theta_min."});
    v(Field<double, Interval>{"alpha", &C::alpha, {0.0, 1.0, true, false},
                              "Step size per active feature, in (0, 1]."});
    v(Field<double, Interval>{"epsilon", &C::epsilon, {0.0, 1.0, false, false},
                              "Initial exploration rate, in [0, 1]."});
    v(Field<double, Interval>{"lambda_", &C::lambda, {0.0, 1.0, false, false}, "Trace decay lambda, in [0, 1]."});
    v(Field<double, Interval>{"gamma", &C::gamma, {0.0, 1.0, false, false}, "Discount, in [0, 1]."});
    v(Field<TraceMode, Any>{"trace_mode", &C::trace_mode, {}, "accumulating (paper) or replacing traces."});
    v(Field<double, Interval>{"trace_cutoff", &C::trace_cutoff, {0.0, 1.0, true, false},
                              "Traces below this are dropped, in (0, 1]."});
    v(Field<std::vector<double>, Increments>{"actions", &C::actions, {},
                                             "Joint increments [rad or m]: non-empty, finite, distinct."});
    v(Field<int, AtLeast>{"episodes", &C::episodes, {1}, "Episodes per target (>= 1)."});
    v(Field<int, AtLeast>{"steps", &C::steps, {1}, "Actions per episode (>= 1)."});
    v(Field<double, AtLeastNumber>{"target_radius", &C::target_radius, {kMinTargetRadius, kMinTargetRadiusWhy},
                                   "[m] goal radius (>= 1e-12)."});
    v(Field<double, Positive>{"reward_quantum", &C::reward_quantum, {},
                              "[m] distance per reward level (> 0; the Solver refuses one for which the reach "
                              "spans more than divergence_limit levels)."});
    v(Field<bool, Any>{"reward_guided", &C::reward_guided, {},
                       "Start episodes from the best pose and halve epsilon on each improvement."});
    v(Field<int, AtLeast>{"greedy_after", &C::greedy_after, {1}, "K: epsilon = 0 after K goal hits (>= 1)."});
    v(Field<bool, Any>{"stop_on_convergence", &C::stop_on_convergence, {},
                       "Stop at the first greedy episode that reaches the goal."});
    v(Field<int, AtLeast>{"attempts", &C::attempts, {1},
                          "Fresh learners (new seeds) tried in turn until one reaches the goal (>= 1; 1 = the paper)."});
    v(Field<SolveMode, Any>{"mode", &C::mode, {},
                            "Which pipeline runs: paper (the paper's single learning stage), precise (learners "
                            "to handover_radius, then the model-free finish) or auto (precise when target_radius "
                            "< refine_below)."});
    v(Field<double, NonNegative>{"refine_below", &C::refine_below, {"never"},
                                 "[m] mode auto: a target_radius below this runs the precise pipeline (0 = never; "
                                 "the paper: 0.008)."});
    v(Field<double, Positive>{"handover_radius", &C::handover_radius, {},
                              "[m] precise_learners: the learners' goal radius before the controller takes over."});
    v(Field<int, AtLeast>{"approach_steps", &C::approach_steps, {1},
                          "precise_learners: actions per episode while approaching the handover radius."});
    v(Field<int, AtLeast>{"approach_episodes", &C::approach_episodes, {1},
                          "precise_learners: episodes of the approach at most (it ends at its first goal hit)."});
    v(Field<double, Positive>{"approach_action_scale", &C::approach_action_scale, {},
                              "precise_learners: multiplies the actions while approaching the handover radius."});
    v(Field<bool, Any>{"keep_learners", &C::keep_learners, {},
                       "solve_sequence: the learners' weights carry over from one target to the next."});
    v(Field<bool, Any>{"precise_learners", &C::precise_learners, {},
                       "Precise solves: the learners approach the handover radius before the controller, and "
                       "restarts are new approaches from rest (off: the controller alone, with uniform restarts)."});
    v(Field<int, AtLeast>{"max_evaluations", &C::max_evaluations, {0},
                          "FK evaluations of one precise solve at most (0 = no limit); then not_reached."});
    v(Field<double, Positive>{"trust_radius", &C::trust_radius, {},
                              "Largest |dq / unit|_2 of one controller step; unit = min(1, upper - lower) per joint."});
    v(Field<double, Interval>{"controller_probe", &C::controller_probe, {0.0, 1.0, true, false},
                              "Probe motion of the controller per joint, as a fraction of its unit, in (0, 1]."});
    v(Field<int, AtLeast>{"controller_patience", &C::controller_patience, {1},
                          "Controller steps without a 0.1 % gain before it re-probes, then restarts (>= 1)."});
    v(Field<bool, Any>{"controller_restarts", &C::controller_restarts, {},
                       "The controller restarts from other poses (remembered ones, then uniform in-limit poses) "
                       "when it stalls; off: the solve ends not_reached where it stalls."});
    v(Field<bool, Any>{"memory", &C::memory, {},
                       "solve_sequence: start from the remembered observation nearest the target."});
    v(Field<bool, Any>{"surrogate", &C::surrogate, {},
                       "solve_sequence: fit a forward model to every observation where the arm's class has one "
                       "(revolute/prismatic chains, planar chains, bent continuum sections) and solve on it first."});
    v(Field<int, AtLeast>{"memory_capacity", &C::memory_capacity, {1, kMaxMemoryCapacity},
                          "Observations solve_sequence remembers at most, in [1, 500000]; beyond it the oldest "
                          "are forgotten."});
    v(Field<double, Interval>{"orientation_tolerance", &C::orientation_tolerance, {0.0, M_PI, true, false},
                              "[rad] pose and direction targets: the largest orientation error reached, in (0, pi] "
                              "(default 0.5 degree)."});
    v(Field<double, Positive>{"orientation_scale", &C::orientation_scale, {},
                              "[m/rad] pose and direction targets: the length a radian of orientation error "
                              "weighs as in the controller's error and the learners' reward."});
    v(Field<double, NonNegative>{"sensor_noise", &C::sensor_noise, {"exact measurements"},
                                 "[m] standard deviation of the tip measurement per coordinate (0 = exact, the "
                                 "default). Above 0: reached means confirmed at `confidence` by repeated "
                                 "observations of the final pose; NaN from fk is a lost measurement, retried."});
    v(Field<double, Interval>{"confidence", &C::confidence, {0.5, 1.0, true, true},
                              "sensor_noise > 0: the confidence of the test that confirms a pose: one outside "
                              "the radius passes with probability <= 1 - confidence; over the confirmations of one "
                              "solve, <= 2.5 (1 - confidence) (the union bound; measured far below). In (0.5, 1)."});
    v(Field<int, AtLeast>{"max_confirmations", &C::max_confirmations, {2},
                          "sensor_noise > 0: observations of one pose at most to confirm or refute that it is "
                          "within the radius (>= 2)."});
    v(Field<double, NonNegative>{"drift_check", &C::drift_check, {"6 x sensor_noise + 10 um"},
                                 "[m] solve_sequence: a remembered tip that far from the tip observed again at its "
                                 "pose means the arm has drifted: the memory, the learnt model and the Jacobian "
                                 "estimate are forgotten (0 = 6 x sensor_noise + 10 um)."});
    v(Field<double, Positive>{"divergence_limit", &C::divergence_limit, {},
                              "|TD error| above this ends the solve as diverged (> 0)."});
    v(Field<double, NonNegative>{"max_seconds", &C::max_seconds, {"no limit"},
                                 "Wall-time budget per solve [s], 0 = none; when it runs out the status is "
                                 "time_limit."});
  }

  /// Table 1 of the paper: the planar 6-DOF arm.
  static SolverConfig paper_planar();
  /// Table 3 of the paper: the Baxter left arm.
  static SolverConfig paper_baxter();
  /// The default config for any robot: paper_planar() for planar arms (r_max = the
  /// arm's reach), paper_baxter() for 3-D KDL chains, and for other 3-D arms (continuum,
  /// function) paper_baxter() with the increments scaled to the narrowest actuator range
  /// (largest = 0.175 / pi of it; a range below 1 % of the widest is degenerate: left out of
  /// the narrowest, with a warning through log.hpp, that joint's steps then clamped at its
  /// limits, so it is nearly locked; function arms also take given ranges R in [0, reach],
  /// theta in [0, pi] so that no fk call is spent on an estimate; docs/arms.md).
  /// Every surface uses it when no preset is named.
  static SolverConfig for_robot(const Robot& robot);

  /// True if a solve with this config can run the learners: the paper's mode (mode paper,
  /// or auto with target_radius >= refine_below) or precise_learners. solve_sequence runs
  /// the precise pipeline, so it runs them only with precise_learners; mode precise
  /// without precise_learners never runs them (and its solver spends no range estimate).
  bool runs_learners() const {
    return precise_learners || mode == SolveMode::Paper || (mode == SolveMode::Auto && target_radius >= refine_below);
  }

  /// Throws std::invalid_argument naming the first field out of range: the rule of
  /// each field, then the rules between fields (r_min < r_max, theta_min < theta_max).
  void validate() const;
};

/// The declared field names, in order.
std::vector<std::string> config_field_names();
/// Sets field `name` from text, as the command lines' `--set name=text` does:
/// numbers, integers, true/false, enum names, comma-separated lists ("40,24,1",
/// "[-0.1,0,0.1]"). Checks the field's own rule. Throws std::invalid_argument
/// naming the field and the text; unknown names list the known ones. "lambda" is
/// accepted for "lambda_".
void set_config_field(SolverConfig& config, const std::string& name, const std::string& text);
/// The config as one JSON object (field name -> value; enums by name).
std::string to_json(const SolverConfig& config);

/// Rule checks of one value, used by the field table; each throws
/// std::invalid_argument with "<name> must ..., got <value>".
namespace rule {
void check(const char* name, int value, const AtLeast& r);
void check(const char* name, const std::array<int, 3>& value, const EachAtLeast& r);
void check(const char* name, double value, const Interval& r);
void check(const char* name, double value, const Positive& r);
void check(const char* name, double value, const AtLeastNumber& r);
void check(const char* name, double value, const NonNegative& r);
void check(const char* name, const std::vector<double>& value, const Increments& r);
template <typename T>
void check(const char*, const T&, const Any&) {}
}  // namespace rule

/// Names of enum values ("replacing", "asymmetric", "estimate", "precise") and back; parse
/// throws std::invalid_argument naming `field` and listing the valid names.
std::string to_string(TraceMode mode);
std::string to_string(OffsetMode mode);
std::string to_string(RangeMode mode);
std::string to_string(SolveMode mode);
TraceMode parse_trace_mode(const std::string& text, const std::string& field = "trace_mode");
OffsetMode parse_offset_mode(const std::string& text, const std::string& field = "offsets");
RangeMode parse_range_mode(const std::string& text, const std::string& field = "ranges");
SolveMode parse_solve_mode(const std::string& text, const std::string& field = "mode");

}  // namespace marl_ik

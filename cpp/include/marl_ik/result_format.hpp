#pragma once
/// \file result_format.hpp
/// The one text and JSON form of a SolveResult, shared by SolveResult.__repr__
/// in Python, `marl_ik solve` (text and --json) and the experiment rows.

#include <string>

#include "marl_ik/solver.hpp"

namespace marl_ik {

/// How to_string lays a result out.
enum class TextLayout {
  Lines,    ///< one "name: value" line per field, names aligned (the CLI's report)
  OneLine,  ///< "status=converged, reached=true, error=3.210 mm, ...": the main fields (__repr__)
};

/// Every field of the result as text: status, reached, error [mm], q [rad],
/// position [m], target [m], episodes, actions, fk_evaluations, goal_hits,
/// attempts, target_distance [m], reach [m], seconds [s] and the number of
/// history records. OneLine leaves out the diagnostics (target, fk_evaluations,
/// goal_hits, attempts, target_distance, reach, seconds).
std::string to_string(const SolveResult& result, TextLayout layout = TextLayout::Lines);

/// Every field as one JSON object on one line (no newline): "status" (name),
/// "reached", "error" [m], "q" [rad], "position" [m], "target" [m], "episodes",
/// "actions", "fk_evaluations", "goal_hits", "attempts", "target_distance" [m],
/// "reach" [m], "seconds" [s]; with `history`, also "history": an object of
/// per-episode lists "accumulated_reward", "best_reward", "steps", "epsilon",
/// "reached_goal", "attempt". Numbers read back exactly; non-finite ones are null.
std::string to_json(const SolveResult& result, bool history = false);

/// The shortest decimal text that reads back as `value` ("0.1", "2", "1e-05"; "nan", "inf").
std::string format_double(double value);

/// `text` as a JSON string literal, quotes included.
std::string json_quote(const std::string& text);

}  // namespace marl_ik

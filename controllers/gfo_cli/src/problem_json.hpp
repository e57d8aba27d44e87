#pragma once
// The `gfo` command's JSON problem format, parsed into the optimizer's types, and its results
// written back. Parsing throws ProblemError at set-up with a message that names the field.

#include "handrig/gfo/solver.hpp"

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace handrig::gfo_json {

struct ProblemError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ProblemSpec {
  std::vector<gfo::Contact> contacts;
  gfo::Wrench wrench{gfo::Wrench::Zero()};
  /// From the optional per-contact "max_normal_force" [N].
  std::vector<gfo::ForceInequality> limits;
};

/// Parses {"contacts": [...], "wrench": [6 numbers]}. Throws ProblemError naming the field
/// (for example "contacts[1].mu: must be a finite number > 0").
ProblemSpec parse_problem(const nlohmann::json& document);
/// Parses JSON text; malformed JSON is a ProblemError too.
ProblemSpec parse_problem_text(std::string_view text);

std::vector<gfo::ContactModel> models_of(const ProblemSpec& problem);

/// The result object printed by `gfo solve` (see docs/gfo.md for the fields).
nlohmann::json result_to_json(const ProblemSpec& problem, const gfo::Formulation& formulation,
                              const gfo::Workspace& workspace, const gfo::SolveResult& result,
                              double solve_time_us, bool with_history);

}  // namespace handrig::gfo_json

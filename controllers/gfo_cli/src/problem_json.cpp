#include "problem_json.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>

namespace handrig::gfo_json {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& field, std::string_view what) {
  throw ProblemError(field + ": " + std::string(what));
}

double finite_number(const json& value, const std::string& field) {
  if (!value.is_number()) fail(field, "must be a number");
  const double v = value.get<double>();
  if (!std::isfinite(v)) fail(field, "must be finite");
  return v;
}

template <int N>
Eigen::Matrix<double, N, 1> finite_vector(const json& value, const std::string& field) {
  if (!value.is_array() || value.size() != N) {
    fail(field, "must be an array of " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = finite_number(value[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]");
  return v;
}

const json& required(const json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) fail(where.empty() ? key : where + "." + key, "is missing");
  return *it;
}

// Every key of `object` must be one of `known`: a misspelt "max_normal_force" would otherwise
// drop a force limit without a word.
void reject_unknown_keys(const json& object, std::initializer_list<std::string_view> known,
                         const std::string& where) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (std::find(known.begin(), known.end(), it.key()) == known.end()) {
      std::string list;
      for (const std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(where.empty() ? it.key() : where + "." + it.key(), "unknown key (known: " + list + ")");
    }
  }
}

}  // namespace

ProblemSpec parse_problem(const json& document) {
  if (!document.is_object()) fail("problem", "must be a JSON object");
  reject_unknown_keys(document, {"contacts", "wrench"}, "");
  ProblemSpec problem;
  const json& contacts = required(document, "contacts", "");
  if (!contacts.is_array() || contacts.empty()) fail("contacts", "must be a non-empty array");
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const std::string where = "contacts[" + std::to_string(i) + "]";
    const json& c = contacts[i];
    if (!c.is_object()) fail(where, "must be an object");
    reject_unknown_keys(c, {"position", "normal", "model", "mu", "mu_t", "tangent", "cost_weight", "max_normal_force"},
                        where);
    gfo::Contact contact;
    contact.position_m = finite_vector<3>(required(c, "position", where), where + ".position");
    contact.normal = finite_vector<3>(required(c, "normal", where), where + ".normal");
    if (gfo::check_contact(gfo::Contact{.normal = contact.normal}) == gfo::InputError::zero_normal) {
      fail(where + ".normal", "must not be zero");
    }
    const json& model = required(c, "model", where);
    if (model == "pcwf") {
      contact.model = gfo::ContactModel::point_with_friction;
    } else if (model == "soft") {
      contact.model = gfo::ContactModel::soft_finger;
    } else {
      fail(where + ".model", "must be \"pcwf\" or \"soft\"");
    }
    contact.mu = finite_number(required(c, "mu", where), where + ".mu");
    if (!(contact.mu > 0.0)) fail(where + ".mu", "must be > 0");
    if (contact.model == gfo::ContactModel::soft_finger) {
      if (!c.contains("mu_t")) fail(where + ".mu_t", "is missing (a soft contact needs its torsional coefficient [m])");
      contact.mu_torsion_m = finite_number(c["mu_t"], where + ".mu_t");
      if (!(contact.mu_torsion_m > 0.0)) fail(where + ".mu_t", "must be > 0");
    }
    if (c.contains("tangent")) {
      contact.has_tangent = true;
      contact.tangent = finite_vector<3>(c["tangent"], where + ".tangent");
    }
    if (c.contains("cost_weight")) {
      contact.cost_weight = finite_number(c["cost_weight"], where + ".cost_weight");
      if (!(contact.cost_weight > 0.0)) fail(where + ".cost_weight", "must be > 0");
    }
    if (c.contains("max_normal_force")) {
      const double limit = finite_number(c["max_normal_force"], where + ".max_normal_force");
      if (!(limit > 0.0)) fail(where + ".max_normal_force", "must be > 0");
      problem.limits.push_back(gfo::normal_force_limit(static_cast<int>(i), limit));
    }
    const gfo::InputError error = gfo::check_contact(contact);
    if (error != gfo::InputError::none) fail(where, gfo::describe(error));
    problem.contacts.push_back(contact);
  }
  problem.wrench = finite_vector<6>(required(document, "wrench", ""), "wrench");
  if (problem.wrench.cwiseAbs().maxCoeff() > gfo::kMaxWrenchMagnitude) {
    fail("wrench", gfo::describe(gfo::InputError::wrench_out_of_range));
  }
  if (problem.contacts.size() > static_cast<std::size_t>(gfo::kMaxContacts)) {
    fail("contacts", std::to_string(problem.contacts.size()) + " contacts: " +
                         std::string(gfo::describe(gfo::InputError::too_many_contacts)));
  }
  return problem;
}

ProblemSpec parse_problem_text(std::string_view text) {
  json document;
  // JSON allows duplicate keys and nlohmann keeps the last: a problem that says "mu" twice is
  // refused instead, as the YAML files of the rig are.
  std::vector<std::vector<std::string>> open_objects;
  std::string duplicate;
  const json::parser_callback_t track_keys = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) {
      open_objects.emplace_back();
    } else if (event == json::parse_event_t::object_end) {
      if (!open_objects.empty()) open_objects.pop_back();
    } else if (event == json::parse_event_t::key && !open_objects.empty()) {
      const std::string key = parsed.get<std::string>();
      std::vector<std::string>& keys = open_objects.back();
      if (std::find(keys.begin(), keys.end(), key) != keys.end() && duplicate.empty()) duplicate = key;
      keys.push_back(key);
    }
    return true;
  };
  try {
    document = json::parse(text, track_keys);
  } catch (const json::exception& error) {  // syntax errors and out-of-range numbers alike
    throw ProblemError(std::string("malformed JSON: ") + error.what());
  }
  if (!duplicate.empty()) fail(duplicate, "duplicate key (each key may appear once per object)");
  return parse_problem(document);
}

std::vector<gfo::ContactModel> models_of(const ProblemSpec& problem) {
  std::vector<gfo::ContactModel> models;
  for (const gfo::Contact& c : problem.contacts) models.push_back(c.model);
  return models;
}

nlohmann::json result_to_json(const ProblemSpec& problem, const gfo::Formulation& formulation,
                              const gfo::Workspace& workspace, const gfo::SolveResult& result,
                              double solve_time_us, bool with_history) {
  json out;
  out["status"] = gfo::to_string(result.status);
  out["algorithm"] = gfo::to_string(result.algorithm);
  out["representation"] = gfo::to_string(formulation.representation());
  out["iterations"] = result.iterations;
  if (result.algorithm == gfo::Algorithm::interior_point) out["inner_iterations"] = result.inner_iterations;
  // One solve, the first of its process: cold caches included (--repeat gives the steady figure).
  out["first_solve_time_us"] = solve_time_us;
  if (result.initial_point_method.has_value()) {
    out["initial_point"] = {{"method", gfo::to_string(*result.initial_point_method)},
                            {"iterations", result.initial_point_iterations}};
  } else {
    out["initial_point"] = {{"method", result.warm_started ? "warm" : "none"}, {"iterations", 0}};
  }
  if (result.reason != gfo::SolveReason::none) out["reason"] = gfo::describe(result.reason);
  if (std::isfinite(result.duality_gap)) out["duality_gap"] = result.duality_gap;
  if (result.has_certificate) {
    out["certificate"] = std::vector<double>(result.certificate.data(), result.certificate.data() + 6);
  }
  if (gfo::has_forces(result)) {
    out["objective"] = result.objective;
    out["residual"] = result.residual;
    out["d2"] = result.d2;
    json contacts = json::array();
    const Eigen::VectorXd& x = workspace.forces();
    for (std::size_t i = 0; i < problem.contacts.size(); ++i) {
      const gfo::ContactBlock& block = formulation.blocks()[i];
      const Eigen::VectorXd xi = x.segment(block.x_offset, block.force_dim);
      const Eigen::Vector3d force = block.frame * xi.head<3>();
      json c;
      c["force"] = {force.x(), force.y(), force.z()};
      c["components"] = std::vector<double>(xi.data(), xi.data() + xi.size());
      c["normal_force"] = xi(2);
      c["torsion"] = block.force_dim == 4 ? xi(3) : 0.0;
      c["cone_margin"] = gfo::cone_margin(problem.contacts[i], xi);
      contacts.push_back(c);
    }
    out["contacts"] = contacts;
  } else {
    out["objective"] = nullptr;
  }
  if (with_history) {
    json history = json::array();
    for (const gfo::IterationRecord& r : workspace.history()) {
      history.push_back({{"phi", r.phi}, {"step", r.step}, {"delta_p2", r.delta_p2}, {"d2", r.d2}});
    }
    out["history"] = history;
  }
  return out;
}

}  // namespace handrig::gfo_json

// handrig_gfo: the grasping-force optimizer (handrig::gfo) as a Python module, numpy in and out.
//
// Every input is converted once into the library's own types with the GIL held: shapes and types
// here (a position is 3 numbers), values by the library (gfo::Formulation's size limits and
// Formulation::update, which runs gfo::check_contact on every contact and checks the wrench).
// A refused input is a ValueError whose text is the field and the library's describe() sentence,
// "contacts[1].normal: normal is zero". Then the GIL is released around the C++ work alone
// (update, solve, copying the forces out), and the result is built into Python objects after.
// See docs/gfo.md "From Python".

#include "handrig/gfo/solver.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace py = pybind11;
namespace gfo = handrig::gfo;

namespace {

// ---------------------------------------------------------------------------------------------
// Conversion from Python, with the field named in every error

[[noreturn]] void fail(const std::string& field, std::string_view what) {
  throw py::value_error(field + ": " + std::string(what));
}

std::string type_name(py::handle value) {
  return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>();
}

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A 1-D array-like of exactly `size` numbers: a list, a tuple or a numpy array of a real dtype.
DoubleArray vector_of(py::handle value, py::ssize_t size, const std::string& field) {
  DoubleArray array = DoubleArray::ensure(value);
  if (array && array.ndim() == 1 && array.shape(0) == size) return array;
  std::string got = " (got ";
  if (!array) {
    got += type_name(value) + ", not an array of numbers)";
  } else {
    got += "shape (";
    for (py::ssize_t d = 0; d < array.ndim(); ++d) got += (d ? ", " : "") + std::to_string(array.shape(d));
    got += array.ndim() == 1 ? ",))" : "))";
  }
  fail(field, "must be an array of " + std::to_string(size) + " numbers" + got);
}

template <int N>
Eigen::Matrix<double, N, 1> fixed_vector(py::handle value, const std::string& field) {
  const DoubleArray array = vector_of(value, N, field);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = array.at(i);
  return v;
}

double number(py::handle value, const std::string& field) {
  if (py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value) || value.is_none()) {
    fail(field, "must be a number (got " + type_name(value) + ")");
  }
  try {
    return value.cast<double>();
  } catch (const py::cast_error&) {
    fail(field, "must be a number (got " + type_name(value) + ")");
  }
}

int int_at_least(py::handle value, int least, const std::string& field) {
  const std::string what = "must be an int >= " + std::to_string(least);
  if (!py::isinstance<py::int_>(value) || py::isinstance<py::bool_>(value)) {
    fail(field, what + " (got " + type_name(value) + ")");
  }
  long long v = 0;
  try {
    v = value.cast<long long>();
  } catch (const py::cast_error&) {
    fail(field, what + " that fits an int");
  }
  if (v < least || v > INT_MAX) fail(field, what + " that fits an int");
  return static_cast<int>(v);
}

bool boolean(py::handle value, const std::string& field) {
  if (!py::isinstance<py::bool_>(value)) fail(field, "must be True or False (got " + type_name(value) + ")");
  return value.cast<bool>();
}

// A name from a fixed list; the list is the library's own names wherever it has them.
template <typename T, std::size_t N>
T choice(py::handle value, const std::string& field, const std::array<std::pair<std::string_view, T>, N>& names) {
  std::string list;
  for (const auto& [name, item] : names) list += (list.empty() ? "" : ", ") + std::string(name);
  if (!py::isinstance<py::str>(value)) fail(field, "must be one of " + list + " (got " + type_name(value) + ")");
  const std::string given = value.cast<std::string>();
  for (const auto& [name, item] : names) {
    if (name == given) return item;
  }
  fail(field, "unknown '" + given + "' (one of " + list + ")");
}

gfo::Representation representation_of(py::handle value) {
  return choice(value, "representation",
                std::array{std::pair{gfo::to_string(gfo::Representation::hhm), gfo::Representation::hhm},
                           std::pair{gfo::to_string(gfo::Representation::bhm), gfo::Representation::bhm}});
}

// The contacts as the library takes them, and the normal-force limits their "max_normal_force"
// keys ask for (the same keys as a `gfo solve` problem file).
struct Grasp {
  std::vector<gfo::Contact> contacts;
  std::vector<gfo::ForceInequality> limits;
};

constexpr std::array<std::string_view, 8> kContactKeys{
    "position", "normal", "model", "mu", "mu_t", "tangent", "cost_weight", "max_normal_force"};

std::string contact_keys() {
  std::string list;
  for (const std::string_view key : kContactKeys) list += (list.empty() ? "" : ", ") + std::string(key);
  return list;
}

// The value of an optional key, or nothing when it is absent or None.
std::optional<py::object> optional_key(const py::dict& contact, const char* key) {
  if (!contact.contains(key)) return std::nullopt;
  py::object value = contact[key];
  if (value.is_none()) return std::nullopt;
  return value;
}

py::object required_key(const py::dict& contact, const char* key, const std::string& where) {
  std::optional<py::object> value = optional_key(contact, key);
  if (!value) fail(where + "." + key, "is missing");
  return *value;
}

Grasp grasp_of(py::handle value) {
  if (!py::isinstance<py::list>(value) && !py::isinstance<py::tuple>(value)) {
    fail("contacts", "must be a list of contacts, each a dict with keys " + contact_keys() + " (got " +
                         type_name(value) + ")");
  }
  const auto sequence = py::reinterpret_borrow<py::sequence>(value);
  Grasp grasp;
  grasp.contacts.reserve(sequence.size());
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const std::string where = "contacts[" + std::to_string(i) + "]";
    const py::object item = sequence[i];
    if (!py::isinstance<py::dict>(item)) {
      fail(where, "must be a dict with keys " + contact_keys() + " (got " + type_name(item) + ")");
    }
    const auto c = py::reinterpret_borrow<py::dict>(item);
    for (const auto item_key : c) {
      const py::handle key = item_key.first;
      const std::string name = py::str(key).cast<std::string>();
      bool known = false;
      for (const std::string_view k : kContactKeys) known = known || k == name;
      if (!known || !py::isinstance<py::str>(key)) fail(where + "." + name, "unknown key (known: " + contact_keys() + ")");
    }
    gfo::Contact contact;
    contact.position_m = fixed_vector<3>(required_key(c, "position", where), where + ".position");
    contact.normal = fixed_vector<3>(required_key(c, "normal", where), where + ".normal");
    contact.model = choice(required_key(c, "model", where), where + ".model",
                           std::array{std::pair{gfo::to_string(gfo::ContactModel::point_with_friction),
                                                gfo::ContactModel::point_with_friction},
                                      std::pair{gfo::to_string(gfo::ContactModel::soft_finger),
                                                gfo::ContactModel::soft_finger}});
    contact.mu = number(required_key(c, "mu", where), where + ".mu");
    // Absent, mu_t stays 0, which the library refuses for a soft contact and ignores otherwise.
    if (const auto mu_t = optional_key(c, "mu_t")) contact.mu_torsion_m = number(*mu_t, where + ".mu_t");
    if (const auto tangent = optional_key(c, "tangent")) {
      contact.has_tangent = true;
      contact.tangent = fixed_vector<3>(*tangent, where + ".tangent");
    }
    if (const auto weight = optional_key(c, "cost_weight")) contact.cost_weight = number(*weight, where + ".cost_weight");
    if (const auto limit = optional_key(c, "max_normal_force")) {
      const double bound = number(*limit, where + ".max_normal_force");
      // The library takes any finite bound (one <= 0 is merely infeasible); `gfo solve` refuses
      // it as a mistake, and so does this module, so that both say the same of the same input.
      if (!(std::isfinite(bound) && bound > 0.0)) fail(where + ".max_normal_force", "must be finite and > 0 [N]");
      grasp.limits.push_back(gfo::normal_force_limit(static_cast<int>(i), bound));
    }
    grasp.contacts.push_back(contact);
  }
  return grasp;
}

// The field an InputError of Formulation::update is about.
std::string field_of(const gfo::InputCheck& check, const std::vector<gfo::Contact>& contacts) {
  const std::string where = "contacts[" + std::to_string(check.contact_index) + "]";
  switch (check.error) {
    case gfo::InputError::none:
    case gfo::InputError::wrong_contact_count:
    case gfo::InputError::too_many_contacts: return "contacts";
    case gfo::InputError::model_changed: return where + ".model";
    case gfo::InputError::non_finite_position:
    case gfo::InputError::position_out_of_range: return where + ".position";
    case gfo::InputError::non_finite_normal:
    case gfo::InputError::zero_normal: return where + ".normal";
    case gfo::InputError::non_finite_tangent:
    case gfo::InputError::tangent_parallel_to_normal: return where + ".tangent";
    case gfo::InputError::non_positive_mu: return where + ".mu";
    case gfo::InputError::non_positive_torsional_mu: return where + ".mu_t";
    case gfo::InputError::friction_out_of_range: {
      // The library's one error covers both coefficients; name the one that is too large.
      const auto index = static_cast<std::size_t>(check.contact_index);
      const bool mu = index < contacts.size() && contacts[index].mu > gfo::kMaxFrictionCoefficient;
      return where + (mu ? ".mu" : ".mu_t");
    }
    case gfo::InputError::non_positive_cost_weight:
    case gfo::InputError::cost_weight_out_of_range: return where + ".cost_weight";
    case gfo::InputError::non_finite_wrench:
    case gfo::InputError::wrench_out_of_range: return "wrench";
    case gfo::InputError::invalid_force_inequality:
    case gfo::InputError::non_positive_normal_force_limit: return where + ".max_normal_force";
  }
  return "contacts";
}

// The settings `gfo solve` exposes as flags, by the same names and with the same defaults.
gfo::SolverSettings settings_of(py::handle algorithm, py::handle tolerance, py::handle initial,
                                py::handle dikin_norm, py::handle max_iterations, py::handle history) {
  gfo::SolverSettings settings;
  std::string list;
  for (const gfo::Algorithm a : gfo::kAllAlgorithms) list += (list.empty() ? "" : ", ") + std::string(gfo::to_string(a));
  if (!py::isinstance<py::str>(algorithm)) fail("algorithm", "must be one of " + list + " (got " + type_name(algorithm) + ")");
  const std::optional<gfo::Algorithm> named = gfo::algorithm_from_string(algorithm.cast<std::string>());
  if (!named) fail("algorithm", "unknown '" + algorithm.cast<std::string>() + "' (one of " + list + ")");
  settings.algorithm = *named;
  settings.stopping = choice(tolerance, "tolerance",
                             std::array{std::pair{std::string_view("tight"), gfo::StoppingRule::tight},
                                        std::pair{std::string_view("paper"), gfo::StoppingRule::paper}});
  using gfo::InitialPointMethod;
  settings.initial_point = choice(
      initial, "initial",
      std::array{std::pair{gfo::to_string(InitialPointMethod::automatic), InitialPointMethod::automatic},
                 std::pair{gfo::to_string(InitialPointMethod::dual), InitialPointMethod::dual},
                 std::pair{gfo::to_string(InitialPointMethod::centre_ray), InitialPointMethod::centre_ray},
                 std::pair{gfo::to_string(InitialPointMethod::han_blocks), InitialPointMethod::han_blocks},
                 std::pair{gfo::to_string(InitialPointMethod::han), InitialPointMethod::han},
                 std::pair{gfo::to_string(InitialPointMethod::gradient), InitialPointMethod::gradient}});
  settings.dikin_norm = choice(dikin_norm, "dikin_norm",
                               std::array{std::pair{std::string_view("g"), gfo::DikinNorm::riemannian},
                                          std::pair{std::string_view("spectral"), gfo::DikinNorm::spectral}});
  // gfo solve's default limit: 200 iterations, 5000 for the linearly converging Algorithm 1.
  if (settings.algorithm == gfo::Algorithm::dikin_euclidean) settings.max_iterations = 5000;
  if (!max_iterations.is_none()) settings.max_iterations = int_at_least(max_iterations, 1, "max_iterations");
  settings.record_history = boolean(history, "history");
  return settings;
}

// ---------------------------------------------------------------------------------------------
// The result, as `gfo solve` prints it, with numpy arrays

struct Result {
  std::string status;
  py::object reason{py::none()};
  std::string algorithm;
  std::string representation;
  int iterations{0};
  int inner_iterations{0};
  std::string initial_point;
  int initial_point_iterations{0};
  bool warm_started{false};
  py::object objective{py::none()};
  py::object residual{py::none()};
  py::object d2{py::none()};
  py::object duality_gap{py::none()};
  py::object certificate{py::none()};
  py::object x{py::none()};
  py::object components{py::none()};
  py::object forces{py::none()};
  py::object normal_forces{py::none()};
  py::object torsions{py::none()};
  py::object history{py::none()};
  double solve_time_us{0.0};
};

// What the C++ side hands back across the GIL boundary: plain C++ values only.
struct Outcome {
  gfo::InputCheck check;
  std::vector<gfo::Contact> checked;        // the contacts the check was about (to name a field)
  int first_limit_contact{-1};              // the contact of the first force limit, if any
  bool refused_warm_with_limits{false};
  gfo::SolveResult result;
  double solve_time_us{0.0};
  Eigen::VectorXd x;
  std::vector<int> offsets;
  std::vector<int> dims;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> forces;
  std::vector<gfo::IterationRecord> history;
};

py::array_t<double> array_of(const double* data, py::ssize_t size) {
  py::array_t<double> array(size);
  std::copy(data, data + size, array.mutable_data());
  return array;
}

Result result_of(const Outcome& out, gfo::Representation representation) {
  const gfo::SolveResult& r = out.result;
  Result result;
  result.status = gfo::to_string(r.status);
  if (r.reason != gfo::SolveReason::none) result.reason = py::str(std::string(gfo::describe(r.reason)));
  result.algorithm = gfo::to_string(r.algorithm);
  result.representation = gfo::to_string(representation);
  result.iterations = r.iterations;
  result.inner_iterations = r.inner_iterations;
  // As `gfo solve`'s "initial_point": the method that ran, or "warm" / "none".
  result.initial_point = r.initial_point_method ? std::string(gfo::to_string(*r.initial_point_method))
                         : r.warm_started       ? "warm"
                                                : "none";
  result.initial_point_iterations = r.initial_point_method ? r.initial_point_iterations : 0;
  result.warm_started = r.warm_started;
  if (std::isfinite(r.duality_gap)) result.duality_gap = py::float_(r.duality_gap);
  if (r.has_certificate) result.certificate = array_of(r.certificate.data(), 6);
  if (gfo::has_forces(r)) {
    result.objective = py::float_(r.objective);
    result.residual = py::float_(r.residual);
    result.d2 = py::float_(r.d2);
    result.x = array_of(out.x.data(), out.x.size());
    const auto k = static_cast<py::ssize_t>(out.offsets.size());
    py::list components;
    py::array_t<double> normal_forces(k);
    py::array_t<double> torsions(k);
    py::array_t<double> forces({k, py::ssize_t{3}});
    auto n = normal_forces.mutable_unchecked<1>();
    auto t = torsions.mutable_unchecked<1>();
    auto f = forces.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < k; ++i) {
      const auto index = static_cast<std::size_t>(i);
      const double* xi = out.x.data() + out.offsets[index];
      components.append(array_of(xi, out.dims[index]));
      n(i) = xi[2];
      t(i) = out.dims[index] == 4 ? xi[3] : 0.0;
      for (py::ssize_t j = 0; j < 3; ++j) f(i, j) = out.forces(i, j);
    }
    result.components = components;
    result.normal_forces = normal_forces;
    result.torsions = torsions;
    result.forces = forces;
  }
  if (!out.history.empty()) {
    const auto m = static_cast<py::ssize_t>(out.history.size());
    py::array_t<double> phi(m), step(m), delta_p2(m), d2(m);
    for (py::ssize_t i = 0; i < m; ++i) {
      const gfo::IterationRecord& h = out.history[static_cast<std::size_t>(i)];
      phi.mutable_at(i) = h.phi;
      step.mutable_at(i) = h.step;
      delta_p2.mutable_at(i) = h.delta_p2;
      d2.mutable_at(i) = h.d2;
    }
    py::dict history;
    history["phi"] = phi;
    history["step"] = step;
    history["delta_p2"] = delta_p2;
    history["d2"] = d2;
    result.history = history;
  }
  result.solve_time_us = out.solve_time_us;
  return result;
}

// ---------------------------------------------------------------------------------------------
// The Solver: a Formulation and its Workspace, sized once for a grasp's contact models

enum class Start : std::uint8_t { cold, warm_from_last, warm_from_previous };

class Solver {
 public:
  // Throws ValueError naming the field when the contacts are refused (at set-up, with the GIL).
  static std::unique_ptr<Solver> create(py::handle contacts, py::handle representation, py::handle history_capacity) {
    Grasp grasp = grasp_of(contacts);
    const gfo::Representation rep = representation_of(representation);
    const int capacity = int_at_least(history_capacity, 0, "history_capacity");
    std::vector<gfo::ContactModel> models;
    for (const gfo::Contact& c : grasp.contacts) models.push_back(c.model);
    std::optional<gfo::Formulation> formulation;
    try {
      formulation.emplace(models, rep);  // refuses no contacts and more than kMaxContacts
    } catch (const std::invalid_argument& error) {
      fail("contacts", error.what());
    }
    const gfo::InputCheck check = formulation->update(grasp.contacts, gfo::Wrench::Zero());
    if (!check) fail(field_of(check, grasp.contacts), gfo::describe(check.error));
    return std::unique_ptr<Solver>(new Solver(std::move(*formulation), std::move(grasp), capacity));
  }

  Result run(std::optional<Grasp> grasp, const gfo::Wrench& wrench, const gfo::SolverSettings& settings,
             Start start, const Eigen::VectorXd& previous) {
    if (settings.record_history && history_capacity_ == 0) {
      fail("history", "this Solver keeps no history: make it with Solver(..., history_capacity=N)");
    }
    Outcome out;
    {
      py::gil_scoped_release release;
      const std::lock_guard<std::mutex> lock(mutex_);
      solve_locked(grasp, wrench, settings, start, previous, out);
    }
    if (!out.check) fail(field_of(out.check, out.checked), gfo::describe(out.check.error));
    if (out.refused_warm_with_limits) {
      fail("contacts[" + std::to_string(out.first_limit_contact) + "].max_normal_force",
           "a warm start from the last result cannot carry force limits (gfo::solve_warm(formulation, "
           "settings, workspace) takes none); pass previous= forces, or solve cold");
    }
    if (out.result.status == gfo::SolveStatus::invalid_input) {
      // gfo solve: exit 1 with the field named. The library's invalid-input verdicts are about
      // the force limits (given to an algorithm other than interior-point) and the dual initial
      // point (asked for a BHM problem or one with force limits).
      std::string field = "algorithm";
      if (out.result.reason == gfo::SolveReason::unsupported_initial_point) {
        field = "initial";
      } else if (out.first_limit_contact >= 0) {
        field = "contacts[" + std::to_string(out.first_limit_contact) + "].max_normal_force";
      }
      fail(field, gfo::describe(out.result.reason));
    }
    return result_of(out, formulation_.representation());
  }

  int contact_count() const { return formulation_.contact_count(); }
  int force_dim() const { return formulation_.force_dim(); }
  gfo::Representation representation() const { return formulation_.representation(); }
  int history_capacity() const { return history_capacity_; }

 private:
  Solver(gfo::Formulation formulation, Grasp grasp, int history_capacity)
      : formulation_(std::move(formulation)),
        workspace_(formulation_, history_capacity, formulation_.contact_count()),
        grasp_(std::move(grasp)),
        history_capacity_(history_capacity) {}

  // Runs without the GIL and under mutex_: no Python object is touched here.
  void solve_locked(std::optional<Grasp>& grasp, const gfo::Wrench& wrench, const gfo::SolverSettings& settings,
                    Start start, const Eigen::VectorXd& previous, Outcome& out) {
    const std::vector<gfo::ForceInequality>& limits = grasp ? grasp->limits : grasp_.limits;
    out.first_limit_contact = limits.empty() ? -1 : limits.front().contact;
    if (start == Start::warm_from_last && !limits.empty()) {
      out.refused_warm_with_limits = true;
      return;
    }
    const std::vector<gfo::Contact>& contacts = grasp ? grasp->contacts : grasp_.contacts;
    out.check = formulation_.update(contacts, wrench);  // leaves the last problem intact if refused
    if (!out.check) {
      out.checked = contacts;
      return;
    }
    if (grasp) grasp_ = std::move(*grasp);
    const auto t0 = std::chrono::steady_clock::now();
    switch (start) {
      case Start::cold: out.result = gfo::solve(formulation_, settings, workspace_, grasp_.limits); break;
      case Start::warm_from_last: out.result = gfo::solve_warm(formulation_, settings, workspace_); break;
      case Start::warm_from_previous:
        out.result = gfo::solve_warm(formulation_, settings, workspace_, previous, grasp_.limits);
        break;
    }
    const auto t1 = std::chrono::steady_clock::now();
    out.solve_time_us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    if (gfo::has_forces(out.result)) {
      out.x = workspace_.forces();
      const auto& blocks = formulation_.blocks();
      out.forces.resize(static_cast<Eigen::Index>(blocks.size()), 3);
      for (std::size_t i = 0; i < blocks.size(); ++i) {
        out.offsets.push_back(blocks[i].x_offset);
        out.dims.push_back(blocks[i].force_dim);
        out.forces.row(static_cast<Eigen::Index>(i)) =
            (blocks[i].frame * out.x.segment<3>(blocks[i].x_offset)).transpose();
      }
    }
    if (settings.record_history) {
      const auto history = workspace_.history();
      out.history.assign(history.begin(), history.end());
    }
  }

  std::mutex mutex_;  // one solve at a time per Solver; threads with their own Solver run in parallel
  gfo::Formulation formulation_;
  gfo::Workspace workspace_;
  Grasp grasp_;  // the contacts (and limits) of the last accepted update
  int history_capacity_{0};
};

std::optional<Grasp> optional_grasp(py::handle contacts) {
  if (contacts.is_none()) return std::nullopt;
  return grasp_of(contacts);
}

constexpr const char* kSettingsDoc = R"(
    algorithm: one of ALGORITHMS, default "newton-recursive" (gfo solve --algorithm)
    tolerance: "tight" (d2 < 1e-10, certified duality gap <= 1e-9) or "paper" (Table II's rules)
    initial: initial-point method "auto", "dual", "centre-ray", "han-blocks", "han" or "gradient"
    dikin_norm: "g" or "spectral" (Remark 1; Algorithms 1-2)
    max_iterations: None for gfo solve's default (200; 5000 for dikin-euclidean), or an int > 0
    history: also return the per-iteration history (phi, step, delta_p2, d2 arrays))";

}  // namespace

PYBIND11_MODULE(handrig_gfo, m) {
  m.doc() =
      "The grasping-force optimizer of handrig (Liu, Xu and Li, IEEE TCST 2004), numpy in and out.\n\n"
      "A contact is a dict with the keys of a `gfo solve` problem file: position (3, m, object frame),\n"
      "normal (3, pointing INTO the object; any non-zero length, only its direction is used), model\n"
      "(\"pcwf\" or \"soft\"), mu (> 0), mu_t (m, soft contacts), tangent (3, optional), cost_weight\n"
      "(optional, default 1) and max_normal_force (N, optional; interior-point only). The wrench (6)\n"
      "is the force [N] and torque about the object origin [N m] the contact forces must exert.\n"
      "Bad input raises ValueError naming the field. See docs/gfo.md \"From Python\".";

  py::tuple algorithms(std::size(gfo::kAllAlgorithms));
  for (std::size_t i = 0; i < std::size(gfo::kAllAlgorithms); ++i) {
    algorithms[i] = py::str(std::string(gfo::to_string(gfo::kAllAlgorithms[i])));
  }
  m.attr("ALGORITHMS") = algorithms;
  m.attr("MAX_CONTACTS") = gfo::kMaxContacts;

  py::class_<Result>(m, "Result",
                     "One solve's verdict and forces, the fields of `gfo solve`'s JSON. Forces are None unless\n"
                     "status is optimal or max_iterations.")
      .def_readonly("status", &Result::status, "optimal, infeasible, max_iterations or numerical_failure")
      .def_readonly("reason", &Result::reason, "why, for every status but optimal (None when optimal)")
      .def_readonly("algorithm", &Result::algorithm)
      .def_readonly("representation", &Result::representation)
      .def_readonly("iterations", &Result::iterations, "steps; centrings for interior-point")
      .def_readonly("inner_iterations", &Result::inner_iterations,
                    "interior-point: the Newton steps of all its centrings; 0 for the other algorithms")
      .def_readonly("initial_point", &Result::initial_point,
                    "the initial-point method that ran (dual, centre-ray, han-blocks, han, gradient), or warm, or none")
      .def_readonly("initial_point_iterations", &Result::initial_point_iterations)
      .def_readonly("warm_started", &Result::warm_started)
      .def_readonly("objective", &Result::objective, "Phi at the forces (dimensionless)")
      .def_readonly("residual", &Result::residual, "||G x - w|| [N, N m]")
      .def_readonly("d2", &Result::d2, "the Newton decrement at the forces")
      .def_readonly("duality_gap", &Result::duality_gap,
                    "certified bound on Phi(x) - Phi* (None where no dual point was built)")
      .def_readonly("certificate", &Result::certificate,
                    "infeasible: y (6) with y.(G x) <= 0 for every admissible x and y.w > 0, where one was found")
      .def_readonly("x", &Result::x, "stacked contact-frame components (force_dim,): t1, t2, normal [N], torsion [N m]")
      .def_readonly("components", &Result::components, "x split per contact: a list of arrays of 3 or 4")
      .def_readonly("forces", &Result::forces, "(k, 3) each contact's force on the object, object frame [N]")
      .def_readonly("normal_forces", &Result::normal_forces, "(k,) [N]")
      .def_readonly("torsions", &Result::torsions, "(k,) moment about the normal [N m], 0 for pcwf")
      .def_readonly("history", &Result::history, "dict of arrays phi, step, delta_p2, d2 (None unless requested)")
      .def_readonly("solve_time_us", &Result::solve_time_us,
                    "wall time of the C++ gfo::solve / solve_warm call alone [us] (steady_clock)")
      .def("__repr__", [](const Result& r) {
        std::string text = "Result(status='" + r.status + "'";
        if (!r.reason.is_none()) text += ", reason=" + py::repr(r.reason).cast<std::string>();
        if (!r.objective.is_none()) text += ", objective=" + py::repr(r.objective).cast<std::string>();
        return text + ", algorithm='" + r.algorithm + "', iterations=" + std::to_string(r.iterations) + ")";
      });

  py::class_<Solver>(m, "Solver",
                     "A grasp's optimizer sized once for its contact models and representation (a gfo::Formulation and\n"
                     "its gfo::Workspace). solve() and solve_warm() may give new contacts of the same models each call\n"
                     "(the contacts given last are kept). One solve at a time per Solver; the GIL is released during it.")
      .def(py::init([](py::object contacts, py::object representation, py::object history_capacity) {
             return Solver::create(contacts, representation, history_capacity);
           }),
           py::arg("contacts"), py::arg("representation") = "hhm", py::arg("history_capacity") = 0,
           "contacts: list of contact dicts (their number and models are fixed from here on)\n"
           "representation: \"hhm\" or \"bhm\"\n"
           "history_capacity: iteration records a solve may keep (history=True needs > 0)")
      .def(
          "solve",
          [](Solver& self, py::object wrench, py::object contacts, py::object algorithm, py::object tolerance,
             py::object initial, py::object dikin_norm, py::object max_iterations, py::object history) {
            std::optional<Grasp> grasp = optional_grasp(contacts);
            const gfo::Wrench w = fixed_vector<6>(wrench, "wrench");
            const gfo::SolverSettings settings =
                settings_of(algorithm, tolerance, initial, dikin_norm, max_iterations, history);
            return self.run(std::move(grasp), w, settings, Start::cold, Eigen::VectorXd());
          },
          py::arg("wrench"), py::arg("contacts") = py::none(), py::kw_only(), py::arg("algorithm") = "newton-recursive",
          py::arg("tolerance") = "tight", py::arg("initial") = "auto", py::arg("dikin_norm") = "g",
          py::arg("max_iterations") = py::none(), py::arg("history") = false,
          (std::string("Solves cold (gfo::solve). contacts: new contacts of the same models, or None for the last.") +
           kSettingsDoc)
              .c_str())
      .def(
          "solve_warm",
          [](Solver& self, py::object wrench, py::object contacts, py::object previous, py::object algorithm,
             py::object tolerance, py::object initial, py::object dikin_norm, py::object max_iterations,
             py::object history) {
            std::optional<Grasp> grasp = optional_grasp(contacts);
            const gfo::Wrench w = fixed_vector<6>(wrench, "wrench");
            Eigen::VectorXd x;
            if (!previous.is_none()) {
              const DoubleArray array = vector_of(previous, self.force_dim(), "previous");
              x = Eigen::Map<const Eigen::VectorXd>(array.data(), array.shape(0));
            }
            const gfo::SolverSettings settings =
                settings_of(algorithm, tolerance, initial, dikin_norm, max_iterations, history);
            return self.run(std::move(grasp), w, settings, previous.is_none() ? Start::warm_from_last : Start::warm_from_previous, x);
          },
          py::arg("wrench"), py::arg("contacts") = py::none(), py::kw_only(), py::arg("previous") = py::none(),
          py::arg("algorithm") = "newton-recursive", py::arg("tolerance") = "tight", py::arg("initial") = "auto",
          py::arg("dikin_norm") = "g", py::arg("max_iterations") = py::none(), py::arg("history") = false,
          (std::string("Solves warm-started (gfo::solve_warm): from this Solver's last forces, re-expressed in the\n"
                       "new contact frames, or from `previous` (force_dim,) given in the CURRENT contact frames;\n"
                       "cold where the start is not strictly admissible (warm_started then says False).") +
           kSettingsDoc)
              .c_str())
      .def_property_readonly("contact_count", &Solver::contact_count)
      .def_property_readonly("force_dim", &Solver::force_dim, "kl: the length of Result.x and of previous")
      .def_property_readonly("representation",
                             [](const Solver& self) { return std::string(gfo::to_string(self.representation())); })
      .def_property_readonly("history_capacity", &Solver::history_capacity);

  m.def(
      "solve",
      [](py::object contacts, py::object wrench, py::object algorithm, py::object representation, py::object tolerance,
         py::object initial, py::object dikin_norm, py::object max_iterations, py::object history) {
        const gfo::SolverSettings settings = settings_of(algorithm, tolerance, initial, dikin_norm, max_iterations, history);
        const gfo::Wrench w = fixed_vector<6>(wrench, "wrench");
        // As gfo solve: a history keeps every iteration.
        const py::int_ capacity(settings.record_history ? settings.max_iterations + 1 : 0);
        const std::unique_ptr<Solver> solver = Solver::create(contacts, representation, capacity);
        return solver->run(std::nullopt, w, settings, Start::cold, Eigen::VectorXd());
      },
      py::arg("contacts"), py::arg("wrench"), py::kw_only(), py::arg("algorithm") = "newton-recursive",
      py::arg("representation") = "hhm", py::arg("tolerance") = "tight", py::arg("initial") = "auto",
      py::arg("dikin_norm") = "g", py::arg("max_iterations") = py::none(), py::arg("history") = false,
      (std::string("One cold solve of one grasp, as `gfo solve` does: Solver(contacts, representation).solve(wrench, ...).\n"
                   "    representation: \"hhm\" or \"bhm\"") +
       kSettingsDoc)
          .c_str());
}

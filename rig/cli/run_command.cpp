// `rig run EXPERIMENT.yaml [--out DIR]`: reads an experiment (docs/experiments.md), makes a new
// run directory (docs/run-directory.md) and runs it.
//
// Two kinds of experiment. `optimizer` (paper-simulation) runs here, in process: every chosen
// algorithm on one grasp, recording each iteration. `manipulation` (paper-lift, paper-regrasp,
// fault-ft-lost, fault-frame-loss) runs on the bus (rig/run's bus runner: `rig emulate` and
// `rig control` as processes on SocketCAN, provided by rig/bus/with_can_bus.sh where no interface
// is named), with `--in-process` the controller and the plant in one process, no bus, or with
// `--virtual-bus` the controller and the emulated devices in one process over the in-process bus.
#include "commands.hpp"
#include "handrig/gfo/solver.hpp"
#include "handrig/hand_description/hand_model.hpp"
#include "handrig/rig_experiment/overrides.hpp"
#include "handrig/rig_record/run_directory.hpp"
#include "handrig/rig_record/run_recorder.hpp"
#include "handrig/rig_record/summary.hpp"
#include "handrig/rig_support/yaml_reader.hpp"
#include "handrig/rig_run/bus_runner.hpp"
#include "handrig/rig_run/check.hpp"
#include "handrig/rig_run/in_process_runner.hpp"
#include "handrig/rig_run/virtual_bus_runner.hpp"
#include "handrig/rig_run/manipulation_experiment.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace handrig::rig_cli {

namespace {

using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// The experiment file. Every error names the file, the key and the line (rig_support::YamlReader).

using ConfigError = rig_support::ConfigError;

struct ContactSpec {
  double u_deg{0.0};  ///< the paper's u_o [deg]: minus the latitude (docs/manipulation.md "Charts")
  double v_deg{0.0};  ///< longitude [deg]
  double mu{0.5};
  std::string model{"pcwf"};
  double mu_torsion_m{0.0};
  double cost_weight{1.0};
};

struct GraspSpec {
  double radius_m{0.110};
  std::vector<ContactSpec> contacts{};
  std::array<double, 6> wrench{0, 0, -5.88, 0, 0, 0};  ///< f_o: force [N], torque [N m]
};

struct OptimizerSpec {
  std::vector<std::string> algorithms{};
  std::vector<std::string> representations{"hhm"};
  std::vector<std::string> stopping{"tight"};
  std::string initial_point{"auto"};
  std::string dikin_norm{"g"};
  int max_iterations{500};
  int timing_repeats{200};
};

struct ExperimentSpec {
  std::vector<std::string> overrides{};  ///< the --set applied, for config.yaml
  std::string name{};
  std::string kind{};
  std::string description{};
  GraspSpec grasp{};
  OptimizerSpec optimizer{};
};

using Reader = rig_support::YamlReader;

std::vector<std::string> algorithm_names() {
  std::vector<std::string> names;
  for (const gfo::Algorithm a : gfo::kAllAlgorithms) names.emplace_back(gfo::to_string(a));
  return names;
}

std::vector<std::string> initial_point_names() {
  std::vector<std::string> names;
  for (const gfo::InitialPointMethod m : gfo::kAllInitialPointMethods) names.emplace_back(gfo::to_string(m));
  return names;
}

GraspSpec parse_grasp(const Reader& r, const YAML::Node& node) {
  GraspSpec g;
  r.only_keys(node, "grasp", {"object", "radius_m", "contacts", "wrench"});
  if (node["object"]) (void)r.choice(node["object"], "grasp.object", {"sphere"});  // checked: the only object
  if (!node["radius_m"]) r.fail(node, "grasp.radius_m", "missing");
  g.radius_m = r.positive(node["radius_m"], "grasp.radius_m");
  const YAML::Node contacts = node["contacts"];
  if (!contacts || !contacts.IsSequence() || contacts.size() < 2) {
    r.fail(contacts ? contacts : node, "grasp.contacts", "must be a list of at least 2 contacts");
  }
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const std::string key = "grasp.contacts[" + std::to_string(i) + "]";
    const YAML::Node c = contacts[i];
    r.only_keys(c, key, {"u_deg", "v_deg", "mu", "model", "mu_torsion_m", "cost_weight"});
    ContactSpec spec;
    if (!c["u_deg"] || !c["v_deg"])
      r.fail(c, key, "needs u_deg and v_deg (the contact's coordinates on the sphere)");
    spec.u_deg = r.number(c["u_deg"], key + ".u_deg");
    spec.v_deg = r.number(c["v_deg"], key + ".v_deg");
    if (std::abs(spec.u_deg) >= 90.0)
      r.fail(c["u_deg"], key + ".u_deg", "must lie strictly between -90 and 90");
    if (c["mu"]) spec.mu = r.positive(c["mu"], key + ".mu");
    if (c["model"]) spec.model = r.choice(c["model"], key + ".model", {"pcwf", "soft"});
    if (spec.model == "soft") {
      if (!c["mu_torsion_m"]) r.fail(c, key + ".mu_torsion_m", "a soft contact needs it");
      spec.mu_torsion_m = r.positive(c["mu_torsion_m"], key + ".mu_torsion_m");
    } else if (c["mu_torsion_m"]) {
      r.fail(c["mu_torsion_m"], key + ".mu_torsion_m", "only a soft contact has one");
    }
    if (c["cost_weight"]) spec.cost_weight = r.positive(c["cost_weight"], key + ".cost_weight");
    g.contacts.push_back(spec);
  }
  if (node["wrench"]) {
    const YAML::Node w = node["wrench"];
    if (!w.IsSequence() || w.size() != 6)
      r.fail(w, "grasp.wrench", "must be a list of 6 numbers (force [N], torque [N m])");
    for (std::size_t i = 0; i < 6; ++i)
      g.wrench[i] = r.number(w[i], "grasp.wrench[" + std::to_string(i) + "]");
  }
  return g;
}

OptimizerSpec parse_optimizer(const Reader& r, const YAML::Node& node) {
  OptimizerSpec o;
  o.algorithms = algorithm_names();
  if (!node) return o;
  r.only_keys(node, "optimizer",
              {"algorithms", "representations", "stopping", "initial_point", "dikin_norm", "max_iterations",
               "timing_repeats"});
  if (node["algorithms"])
    o.algorithms = r.choices(node["algorithms"], "optimizer.algorithms", algorithm_names());
  if (node["representations"]) {
    o.representations = r.choices(node["representations"], "optimizer.representations", {"hhm", "bhm"});
  }
  if (node["stopping"]) o.stopping = r.choices(node["stopping"], "optimizer.stopping", {"tight", "paper"});
  if (node["initial_point"]) {
    o.initial_point = r.choice(node["initial_point"], "optimizer.initial_point", initial_point_names());
  }
  if (node["dikin_norm"])
    o.dikin_norm = r.choice(node["dikin_norm"], "optimizer.dikin_norm", {"g", "spectral"});
  if (node["max_iterations"])
    o.max_iterations = r.positive_int(node["max_iterations"], "optimizer.max_iterations");
  if (node["timing_repeats"])
    o.timing_repeats = r.positive_int(node["timing_repeats"], "optimizer.timing_repeats");
  return o;
}

// ---------------------------------------------------------------------------------------------
// The resolved configuration: every default filled in, written into the run directory.

std::string resolved_yaml(const ExperimentSpec& e, const std::string& source) {
  YAML::Emitter out;
  std::string comment = "resolved from " + source + " by rig run: every default filled in";
  for (const std::string& set : e.overrides) comment += "\n--set " + set;
  out << YAML::Comment(comment);
  out << YAML::BeginMap;
  out << YAML::Key << "experiment" << YAML::Value << e.name;
  out << YAML::Key << "kind" << YAML::Value << e.kind;
  out << YAML::Key << "description" << YAML::Value << e.description;
  out << YAML::Key << "grasp" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "object" << YAML::Value << "sphere";
  out << YAML::Key << "radius_m" << YAML::Value << e.grasp.radius_m;
  out << YAML::Key << "contacts" << YAML::Value << YAML::BeginSeq;
  for (const ContactSpec& c : e.grasp.contacts) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "u_deg" << YAML::Value << c.u_deg << YAML::Key << "v_deg" << YAML::Value << c.v_deg;
    out << YAML::Key << "mu" << YAML::Value << c.mu << YAML::Key << "model" << YAML::Value << c.model;
    if (c.model == "soft") out << YAML::Key << "mu_torsion_m" << YAML::Value << c.mu_torsion_m;
    out << YAML::Key << "cost_weight" << YAML::Value << c.cost_weight;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "wrench" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const double w : e.grasp.wrench) out << w;
  out << YAML::EndSeq << YAML::EndMap;
  const OptimizerSpec& o = e.optimizer;
  out << YAML::Key << "optimizer" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "algorithms" << YAML::Value << YAML::Flow << o.algorithms;
  out << YAML::Key << "representations" << YAML::Value << YAML::Flow << o.representations;
  out << YAML::Key << "stopping" << YAML::Value << YAML::Flow << o.stopping;
  out << YAML::Key << "initial_point" << YAML::Value << o.initial_point;
  out << YAML::Key << "dikin_norm" << YAML::Value << o.dikin_norm;
  out << YAML::Key << "max_iterations" << YAML::Value << o.max_iterations;
  out << YAML::Key << "timing_repeats" << YAML::Value << o.timing_repeats;
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

// ---------------------------------------------------------------------------------------------
// The optimizer experiment.

std::vector<gfo::Contact> contacts_of(const GraspSpec& g) {
  std::vector<gfo::Contact> contacts;
  constexpr double kDeg = std::numbers::pi / 180.0;
  for (const ContactSpec& c : g.contacts) {
    gfo::Contact contact;
    // The paper's object coordinates alpha_o = (u, v), as in a manipulation experiment; the object
    // frame at the sphere's centre.
    const Eigen::Vector3d outward = hand_description::outward_normal(hand_description::object_chart_site(c.u_deg * kDeg, c.v_deg * kDeg));
    contact.position_m = g.radius_m * outward;
    contact.normal = -outward;  // into the object
    contact.model = c.model == "soft" ? gfo::ContactModel::soft_finger : gfo::ContactModel::point_with_friction;
    contact.mu = c.mu;
    contact.mu_torsion_m = c.mu_torsion_m;
    contact.cost_weight = c.cost_weight;
    contacts.push_back(contact);
  }
  return contacts;
}

constexpr int kMaxFingersInCsv = 3;

rig_record::CsvSchema iterations_schema(const OptimizerSpec& o) {
  std::vector<rig_record::Column> c;
  c.push_back({"algorithm", o.algorithms, "the algorithm"});
  c.push_back({"representation", o.representations, "friction-cone representation (hhm, bhm)"});
  c.push_back({"stopping", o.stopping, "stopping rule (tight: d2 < 1e-10; paper: Table II)"});
  c.push_back({"iteration", {}, "k: 0 is the initial point, the last row the solution"});
  c.push_back({"cost", {}, "Phi(P(k)) at the row's forces (dual-newton: the dual function)"});
  c.push_back({"step", {}, "step size used from P(k) to P(k+1) (nan on the last row)"});
  c.push_back({"delta_p2", {}, "Tr((P(k+1) - P(k))^2) (nan on the last row)"});
  c.push_back({"d2", {}, "d2(P(k)), the Newton decrement"});
  static constexpr const char* kAxes[3] = {"x", "y", "z"};
  for (int f = 1; f <= kMaxFingersInCsv; ++f) {
    for (const char* axis : kAxes) {
      c.push_back({"finger" + std::to_string(f) + "_force_" + axis + "_n",
                   {},
                   std::string("x_i(k), contact-frame ") + axis + " (z: normal) [N]"});
    }
  }
  return rig_record::CsvSchema(std::move(c));
}

/// Algorithm 4's inner recursion per outer step (the paper's Fig. 12), one row per term.
rig_record::CsvSchema step_recursion_schema(const OptimizerSpec& o) {
  std::vector<rig_record::Column> c;
  c.push_back({"algorithm", o.algorithms, "the algorithm (newton-recursive only)"});
  c.push_back({"representation", o.representations, "friction-cone representation (hhm, bhm)"});
  c.push_back({"stopping", o.stopping, "stopping rule"});
  c.push_back({"iteration", {}, "k, the outer step (0: from P(0) to P(1))"});
  c.push_back({"inner", {}, "l, the term of the recursion (-1: alpha_k(-1) = 0)"});
  c.push_back({"alpha", {}, "alpha_k(l), the step size estimate"});
  c.push_back({"lambda", {}, "lambda_k(l) = -phi'(alpha_k(l)) / sqrt(phi''(alpha_k(l)))"});
  return rig_record::CsvSchema(std::move(c));
}

std::size_t index_in(const std::vector<std::string>& list, const std::string& value) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (list[i] == value) return i;
  }
  return 0;
}

gfo::SolverSettings settings_for(const OptimizerSpec& o, gfo::Algorithm algorithm,
                                 const std::string& stopping) {
  gfo::SolverSettings s;
  s.algorithm = algorithm;
  s.stopping = stopping == "paper" ? gfo::StoppingRule::paper : gfo::StoppingRule::tight;
  s.initial_point = *gfo::initial_point_from_string(o.initial_point);
  s.dikin_norm = o.dikin_norm == "spectral" ? gfo::DikinNorm::spectral : gfo::DikinNorm::riemannian;
  s.max_iterations = o.max_iterations;
  return s;
}

// The paper's Table III: iterations of Algorithms 1-5 on this problem (no sixth).
json paper_table_iii() {
  return {{"dikin-euclidean", 5},
          {"dikin-riemannian", 2},
          {"newton-estimated", 6},
          {"newton-recursive", 2},
          {"interior-point", 2}};
}

int record_optimizer_run(const ExperimentSpec& e, const std::vector<gfo::ContactModel>& models,
                         const std::vector<gfo::Contact>& contacts, const gfo::Wrench& wrench,
                         const rig_record::RunDirectory& run, std::chrono::system_clock::time_point started,
                         std::chrono::steady_clock::time_point wall_start);

int run_optimizer(const ExperimentSpec& e, const std::string& source, const std::filesystem::path& out) {
  const std::vector<gfo::Contact> contacts = contacts_of(e.grasp);
  if (static_cast<int>(contacts.size()) > kMaxFingersInCsv) {
    throw ConfigError(source + ": grasp.contacts: iterations.csv has room for " +
                      std::to_string(kMaxFingersInCsv) + " contacts, the experiment has " +
                      std::to_string(contacts.size()));
  }
  std::vector<gfo::ContactModel> models;
  for (const gfo::Contact& c : contacts) models.push_back(c.model);
  gfo::Wrench wrench;
  for (int i = 0; i < 6; ++i) wrench(i) = e.grasp.wrench[static_cast<std::size_t>(i)];
  // Check the grasp before making a run directory: a bad input leaves nothing behind.
  {
    gfo::Formulation check(models, gfo::Representation::hhm);
    const gfo::InputCheck result = check.update(contacts, wrench);
    if (!result) {
      throw ConfigError(source + ": grasp.contacts[" + std::to_string(result.contact_index) +
                        "]: " + std::string(gfo::describe(result.error)));
    }
  }

  const auto started = std::chrono::system_clock::now();
  const auto wall_start = std::chrono::steady_clock::now();
  const rig_record::RunDirectory run = rig_record::RunDirectory::create(out, e.name, e.kind, started);
  rig_record::write_new_file(run.file("config.yaml"), resolved_yaml(e, source));
  std::printf("rig run: %s -> %s\n", e.name.c_str(), run.path().c_str());
  try {
    return record_optimizer_run(e, models, contacts, wrench, run, started, wall_start);
  } catch (const std::exception& error) {
    // The run had begun: say in its summary how it ended, then report the error.
    json summary = rig_record::incomplete_summary(e.name, e.kind, started);
    summary["status"] = "aborted";
    summary["error"] = error.what();
    summary["finished_utc"] = rig_record::utc_iso8601(std::chrono::system_clock::now());
    rig_record::replace_file_atomically(run.file("summary.json"), summary.dump(2) + "\n");
    throw;
  }
}

int record_optimizer_run(const ExperimentSpec& e, const std::vector<gfo::ContactModel>& models,
                         const std::vector<gfo::Contact>& contacts, const gfo::Wrench& wrench,
                         const rig_record::RunDirectory& run, std::chrono::system_clock::time_point started,
                         std::chrono::steady_clock::time_point wall_start) {
  const OptimizerSpec& o = e.optimizer;
  rig_record::RunRecorder recorder(run, "iterations.csv", iterations_schema(o),
                               rig_record::RecorderOptions{.row_capacity = 1 << 14});
  auto elapsed_s = [&wall_start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  recorder.push(rig_record::make_event(0.0, rig_record::EventKind::info, "rig", "run started: " + e.name));

  json cases = json::array();
  bool all_solved = true;
  const rig_record::CsvSchema recursion_schema = step_recursion_schema(o);
  std::string recursion_csv = recursion_schema.header_line();
  std::vector<char> line(rig_record::kMaxRowChars);
  for (const std::string& rep_name : o.representations) {
    const gfo::Representation rep = rep_name == "bhm" ? gfo::Representation::bhm : gfo::Representation::hhm;
    gfo::Formulation formulation(models, rep);
    (void)formulation.update(contacts, wrench);
    gfo::Workspace workspace(formulation, o.max_iterations + 1);
    for (const std::string& stopping : o.stopping) {
      for (const std::string& name : o.algorithms) {
        const gfo::Algorithm algorithm = *gfo::algorithm_from_string(name);
        gfo::SolverSettings settings = settings_for(o, algorithm, stopping);
        settings.record_history = true;
        const gfo::SolveResult result = gfo::solve(formulation, settings, workspace);
        const std::vector<gfo::IterationRecord> history(workspace.history().begin(),
                                                        workspace.history().end());
        for (const gfo::StepRecursionRecord& term : workspace.step_recursion()) {
          rig_record::Row row;
          row.values[0] = static_cast<double>(index_in(o.algorithms, name));
          row.values[1] = static_cast<double>(index_in(o.representations, rep_name));
          row.values[2] = static_cast<double>(index_in(o.stopping, stopping));
          row.values[3] = term.iteration;
          row.values[4] = term.inner;
          row.values[5] = term.alpha;
          row.values[6] = term.lambda;
          recursion_csv.append(line.data(), rig_record::format_row(recursion_schema, row, line));
        }
        const Eigen::VectorXd final_forces = workspace.forces();
        const bool has_forces =
            result.status == gfo::SolveStatus::optimal || result.status == gfo::SolveStatus::max_iterations;
        if (result.status != gfo::SolveStatus::optimal) all_solved = false;

        // One row per iterate. The optimizer keeps Phi, the step, Tr(dP^2) and d2 per iteration
        // but not the forces, so x(k) comes from the same solve stopped after k iterations: the
        // algorithms are deterministic, so that is the k-th iterate of the full solve.
        const int iterations = has_forces ? result.iterations : 0;
        for (int k = 0; k <= iterations; ++k) {
          rig_record::Row row;
          row.values.fill(std::nan(""));
          row.values[0] = static_cast<double>(index_in(o.algorithms, name));
          row.values[1] = static_cast<double>(index_in(o.representations, rep_name));
          row.values[2] = static_cast<double>(index_in(o.stopping, stopping));
          row.values[3] = k;
          const auto kk = static_cast<std::size_t>(k);
          if (kk < history.size()) {
            row.values[4] = history[kk].phi;
            row.values[5] = history[kk].step;
            row.values[6] = history[kk].delta_p2;
            row.values[7] = history[kk].d2;
          } else if (k == iterations) {
            row.values[4] = result.objective;
            row.values[7] = result.d2;
          }
          Eigen::VectorXd x = final_forces;
          bool have_x = has_forces;
          if (k < iterations) {
            gfo::SolverSettings capped = settings_for(o, algorithm, stopping);
            capped.max_iterations = k;
            const gfo::SolveResult partial = gfo::solve(formulation, capped, workspace);
            have_x = partial.status == gfo::SolveStatus::optimal ||
                     partial.status == gfo::SolveStatus::max_iterations;
            x = workspace.forces();
          }
          if (have_x && algorithm != gfo::Algorithm::dual_newton) {
            // Phi and d2 at the row's own forces. The interior-point history keeps them after
            // each centring, one iterate later than the primal algorithms' history does, so
            // they are evaluated here for every algorithm alike. The dual keeps its history:
            // its cost column is the dual function (docs/run-directory.md).
            double phi = 0.0;
            double d2 = 0.0;
            if (gfo::evaluate_objective(formulation, workspace, x, phi, d2)) {
              row.values[4] = phi;
              row.values[7] = d2;
            }
          }
          if (have_x) {
            for (std::size_t f = 0; f < formulation.blocks().size(); ++f) {
              const gfo::ContactBlock& block = formulation.blocks()[f];
              for (int a = 0; a < 3; ++a)
                row.values[8 + 3 * f + static_cast<std::size_t>(a)] = x(block.x_offset + a);
            }
          }
          while (!recorder.push(row))
            std::this_thread::sleep_for(std::chrono::milliseconds(1));  // not a cyclic path
        }

        // Time per solve: the same solve without the history, repeated.
        rig_record::PercentileBuffer times(static_cast<std::size_t>(o.timing_repeats));
        gfo::SolverSettings timed = settings_for(o, algorithm, stopping);
        for (int repeat = 0; repeat < o.timing_repeats; ++repeat) {
          const auto t0 = std::chrono::steady_clock::now();
          (void)gfo::solve(formulation, timed, workspace);
          const auto t1 = std::chrono::steady_clock::now();
          times.add(std::chrono::duration<double, std::micro>(t1 - t0).count());
        }

        json c;
        c["algorithm"] = name;
        c["representation"] = rep_name;
        c["stopping"] = stopping;
        c["status"] = gfo::to_string(result.status);
        if (result.reason != gfo::SolveReason::none) c["reason"] = gfo::describe(result.reason);
        c["iterations"] = result.iterations;
        c["initial_point"] = {
            {"method", result.initial_point_method ? std::string(gfo::to_string(*result.initial_point_method))
                                                   : "none"},
            {"iterations", result.initial_point_iterations}};
        c["final_cost"] = has_forces ? rig_record::number_or_null(result.objective) : json(nullptr);
        c["d2"] = has_forces ? rig_record::number_or_null(result.d2) : json(nullptr);
        c["residual"] = has_forces ? rig_record::number_or_null(result.residual) : json(nullptr);
        c["solve_time_us"] = {{"p50", rig_record::number_or_null(times.percentile(50))},
                              {"p99", rig_record::number_or_null(times.percentile(99))},
                              {"max", rig_record::number_or_null(times.max())},
                              {"repeats", o.timing_repeats}};
        json forces = json::array();
        if (has_forces) {
          for (const gfo::ContactBlock& block : formulation.blocks()) {
            const Eigen::VectorXd xi = final_forces.segment(block.x_offset, block.force_dim);
            const Eigen::Vector3d object = block.frame * xi.head<3>();
            forces.push_back({{"contact_frame_n", std::vector<double>(xi.data(), xi.data() + xi.size())},
                              {"object_frame_n", {object.x(), object.y(), object.z()}}});
          }
        }
        c["forces"] = forces;
        cases.push_back(c);
        recorder.push(rig_record::make_event(elapsed_s(), rig_record::EventKind::info, "gfo",
                                         name + " (" + rep_name + ", " + stopping +
                                             "): " + std::string(gfo::to_string(result.status)) + " in " +
                                             std::to_string(result.iterations) + " iterations"));
        std::printf("  %-17s %s %-5s %-10s %3d iterations  cost %.12g  %.2f us\n", name.c_str(),
                    rep_name.c_str(), stopping.c_str(), std::string(gfo::to_string(result.status)).c_str(),
                    result.iterations, result.objective, times.percentile(50));
      }
    }
  }
  recorder.push(rig_record::make_event(elapsed_s(), rig_record::EventKind::info, "rig", "run finished"));
  const rig_record::RecorderStats stats = recorder.finish();
  if (std::find(o.algorithms.begin(), o.algorithms.end(), "newton-recursive") != o.algorithms.end())
    rig_record::write_new_file(run.file("step_recursion.csv"), recursion_csv);

  json summary = rig_record::incomplete_summary(e.name, e.kind, started);
  summary["status"] = "completed";
  summary["finished_utc"] = rig_record::utc_iso8601(std::chrono::system_clock::now());
  summary["duration_s"] = elapsed_s();
  summary["all_optimal"] = all_solved;
  summary["problem"] = {{"object", "sphere"},
                        {"radius_m", e.grasp.radius_m},
                        {"contacts", e.grasp.contacts.size()},
                        {"wrench", e.grasp.wrench}};
  summary["cases"] = cases;
  summary["paper_table_iii_iterations"] = paper_table_iii();
  summary["record"] = {{"rows_written", stats.rows_written},
                       {"rows_dropped", stats.rows_dropped},
                       {"events_written", stats.events_written},
                       {"write_errors", stats.write_errors}};
  rig_record::replace_file_atomically(run.file("summary.json"), summary.dump(2) + "\n");
  if (stats.rows_dropped > 0 || stats.write_errors > 0) {
    std::fprintf(stderr, "rig run: the record is incomplete: %llu rows dropped, %llu write errors\n",
                 static_cast<unsigned long long>(stats.rows_dropped),
                 static_cast<unsigned long long>(stats.write_errors));
    return 1;
  }
  return 0;
}

using rig_run::RunMode;

/// --virtual-bus, with or without --realtime.
bool on_virtual_bus(RunMode mode) { return mode == RunMode::virtual_bus || mode == RunMode::virtual_bus_realtime; }

/// A reader's error about a key a --set gave says so (the line it names is the file's, or none).
[[noreturn]] void rethrow_with_overrides(const rig_support::ConfigError& error, const std::vector<std::string>& sets) {
  const std::string what = error.what();
  for (std::size_t i = 0; i < sets.size(); ++i) {
    const std::string key = rig_experiment::override_keys(sets)[i];
    if (what.find(": " + key + " ") != std::string::npos || what.find(": " + key + ":") != std::string::npos)
      throw ConfigError(what + " (the value given by --set " + sets[i] + ")");
  }
  throw error;
}

/// An experiment file read with its --set applied: one of the two kinds.
struct ParsedExperiment {
  std::optional<ExperimentSpec> optimizer{};
  std::optional<rig_run::ManipulationExperiment> manipulation{};
};

ParsedExperiment parse_experiment(YAML::Node root, const std::string& path, const std::vector<std::string>& sets) try {
  rig_experiment::apply_overrides(root, sets);
  const Reader r(path);
  if (!root.IsMap()) r.fail(root, "(top level)", "must be a mapping with experiment and kind");
  ExperimentSpec e;
  if (!root["experiment"]) r.fail(root, "experiment", "missing (the experiment's name)");
  e.name = r.text(root["experiment"], "experiment");
  if (!root["kind"]) r.fail(root, "kind", "missing (optimizer or manipulation)");
  e.kind = r.choice(root["kind"], "kind", {"optimizer", "manipulation"});
  ParsedExperiment parsed;
  if (e.kind == "manipulation") {
    parsed.manipulation = rig_run::parse_manipulation(root, path);
    parsed.manipulation->overrides = sets;
    return parsed;
  }
  r.only_keys(root, "", {"experiment", "kind", "description", "grasp", "optimizer"});
  if (root["description"]) e.description = r.text(root["description"], "description");
  if (!root["grasp"]) r.fail(root, "grasp", "missing (the object, the contacts and the wrench)");
  e.grasp = parse_grasp(r, root["grasp"]);
  e.optimizer = parse_optimizer(r, root["optimizer"]);
  e.overrides = sets;
  parsed.optimizer = std::move(e);
  return parsed;
} catch (const rig_support::ConfigError& error) {
  rethrow_with_overrides(error, sets);
}


void refuse_optimizer_elsewhere(RunMode mode) {
  if (mode != RunMode::bus) {
    throw std::invalid_argument(std::string{mode == RunMode::in_process ? "--in-process" : "--virtual-bus"} +
                                " is for manipulation experiments; an optimizer experiment always runs in process");
  }
}

int run_experiment(const std::string& path, const std::string& out, RunMode mode, rig_run::BusRunOptions bus,
                   const rig_run::VirtualBusOptions& virtual_bus, const std::vector<std::string>& sets) {
  YAML::Node root = rig_support::load_yaml_file(path);
  ParsedExperiment parsed = parse_experiment(root, path, sets);
  if (parsed.manipulation) {
    const rig_run::ManipulationExperiment& experiment = *parsed.manipulation;
    if (mode == RunMode::in_process) return rig_run::run_in_process(experiment, out).exit_status;
    if (on_virtual_bus(mode)) return rig_run::run_on_virtual_bus(experiment, out, virtual_bus).exit_status;
    bus.experiment_file = path;
    // rig control reads the file itself: with overrides it reads the document as they made it.
    if (!sets.empty()) bus.experiment_text = YAML::Dump(root) + "\n";
    bus.out = out;
    return rig_run::run_on_bus(experiment, bus);
  }
  refuse_optimizer_elsewhere(mode);
  return run_optimizer(*parsed.optimizer, path, out);
}

/// `rig run --check`: the experiment read, checked and resolved as the run would be, no run made.
/// Returns the resolved configuration (config.yaml's text). Throws what the run would throw
/// before its run directory exists.
std::string check_experiment(const YAML::Node& file_root, const std::string& path, rig_run::RunMode mode,
                             const std::vector<std::string>& sets) {
  ParsedExperiment parsed = parse_experiment(YAML::Clone(file_root), path, sets);
  if (parsed.manipulation) {
    const rig_run::ManipulationExperiment& e = *parsed.manipulation;
    rig_run::check_run(e, mode);
    return rig_run::resolved_yaml(e, rig_run::to_string(mode));
  }
  refuse_optimizer_elsewhere(mode);
  return resolved_yaml(*parsed.optimizer, path);
}

/// `--check --variants FILE`: FILE is a JSON array of variants, each an array of KEY=VALUE
/// applied after the command line's --set. Prints one JSON line per variant, in order:
/// {"variant": i, "ok": true, "resolved": TEXT} or {"variant": i, "ok": false, "error": TEXT}.
/// Returns 0 when every variant is good. The file is read once: a campaign checks all its runs
/// in one process (rig sweep).
int check_variants(const std::string& path, rig_run::RunMode mode, const std::vector<std::string>& sets,
                   const std::string& variants_file) {
  std::ifstream in(variants_file);
  if (!in) throw std::runtime_error("--variants: cannot read " + variants_file);
  json variants;
  try {
    variants = json::parse(in);
  } catch (const json::exception& error) {
    throw std::invalid_argument("--variants: " + variants_file + " is not JSON: " + error.what());
  }
  if (!variants.is_array()) throw std::invalid_argument("--variants: " + variants_file + " must hold a JSON array");
  const YAML::Node root = rig_support::load_yaml_file(path);
  int status = 0;
  for (std::size_t i = 0; i < variants.size(); ++i) {
    json line{{"variant", i}};
    try {
      if (!variants[i].is_array()) throw std::invalid_argument("variant " + std::to_string(i) + " is not an array");
      std::vector<std::string> all = sets;
      for (const json& set : variants[i]) {
        if (!set.is_string()) throw std::invalid_argument("variant " + std::to_string(i) + ": not a KEY=VALUE string");
        all.push_back(set.get<std::string>());
      }
      line["resolved"] = check_experiment(root, path, mode, all);
      line["ok"] = true;
    } catch (const std::exception& error) {
      line["ok"] = false;
      line["error"] = error.what();
      status = 1;
    }
    std::printf("%s\n", line.dump().c_str());
  }
  std::fflush(stdout);
  return status;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_status) {
  // CLI11 binds options to storage that must outlive parsing; one `rig run` per process.
  struct Options {
    std::string experiment{};
    std::string out{"runs"};
    std::vector<std::string> interfaces{};
    bool lockstep{false};
    bool realtime{false};
    bool in_process{false};
    bool virtual_bus{false};
    int fifo_priority{0};
    std::vector<std::string> sets{};
    std::string run_directory{};
    bool no_progress{false};
    bool no_emulator{false};
    bool check{false};
    std::string variants{};
  };
  static Options options;
  CLI::App* command{app.add_subcommand("run", "run an experiment (YAML) into a new run directory")};
  command->add_option("experiment", options.experiment, "the experiment file (rig/experiments/*.yaml)")
      ->required();
  command
      ->add_option("--out", options.out,
                   "directory that holds the runs; each run makes a new directory in it")
      ->capture_default_str();
  command->add_option("--iface", options.interfaces, "CAN interface(s) (manipulation experiments)");
  CLI::Option* lockstep =
      command->add_flag("--lockstep", options.lockstep, "lockstep time (manipulation experiments)");
  command->add_flag("--realtime", options.realtime, "wall-clock time (manipulation experiments)")
      ->excludes(lockstep);
  CLI::Option* in_process = command->add_flag(
      "--in-process", options.in_process, "manipulation experiments: the controller and the plant in one process, no bus");
  command
      ->add_flag("--virtual-bus", options.virtual_bus,
                 "manipulation experiments: the controller and the emulated devices in one process over the "
                 "in-process CAN bus, with the wire's timing (bus.wire), lockstep")
      ->excludes(in_process);
  command->add_option("--set", options.sets,
                      "KEY=VALUE: override a key of the experiment by its dotted path (controller.mu=0.4, "
                      "plant.object.mass_kg=0.8, grasp.contacts_deg.1=[0, -90]), checked like the file; "
                      "config.yaml lists them")
      ->take_all();
  command->add_option("--fifo-priority", options.fifo_priority,
                      "--virtual-bus --realtime: ask for SCHED_FIFO at this priority (1-99) for the controller, one "
                      "lower for the emulator's plant (needs CAP_SYS_NICE or an RLIMIT_RTPRIO; the summary says what "
                      "the run got)")
      ->check(CLI::Range(1, 99));
  command->add_flag("--no-progress", options.no_progress, "no progress line, even on a terminal");
  command->add_flag("--no-emulator", options.no_emulator,
                    "on the bus: start no emulator (a real hand, or `rig emulate` run by hand): only the controller "
                    "and the bus log");
  CLI::Option* check = command->add_flag(
      "--check", options.check,
      "read, check and resolve the experiment (with its --set) as the run would, print the resolved configuration "
      "(config.yaml) and exit: no run is made");
  command
      ->add_option("--variants", options.variants,
                   "with --check: a JSON array of variants (each an array of KEY=VALUE, applied after the --set); "
                   "prints one JSON line per variant (rig sweep checks a campaign so)")
      ->needs(check);
  // The providing `rig run` starts this command again on the bus it made, into the run directory
  // it made: not for users.
  command->add_option("--run-dir", options.run_directory)->group("");
  command->callback([&exit_status, command] {
    try {
      // A flag that would do nothing is refused, naming it: a run in one process has no
      // interfaces and no processes; `--in-process` has no bus to be real-time over (that is
      // `--virtual-bus --realtime`).
      if (options.in_process || options.virtual_bus) {
        const char* mode = options.in_process ? "--in-process" : "--virtual-bus";
        const char* refused = !options.interfaces.empty()                  ? "--iface"
                              : options.lockstep && options.in_process      ? "--lockstep"
                              : options.no_emulator                         ? "--no-emulator"
                              : options.realtime && options.in_process      ? "--realtime"
                                                                            : nullptr;
        if (refused != nullptr) {
          throw std::invalid_argument(
              std::string{refused} + " does not apply with " + mode +
              (std::string_view{refused} == "--realtime"
                   ? ": the plant in process steps with the controller, lockstep; real time in one process runs the "
                     "emulated devices over the in-process bus: --virtual-bus --realtime"
                   : ": a run in one process has no interfaces or processes"));
        }
      }
      if (options.fifo_priority != 0 && !(options.virtual_bus && options.realtime)) {
        throw std::invalid_argument("--fifo-priority applies to --virtual-bus --realtime only (rig control and rig "
                                    "emulate on a bus take their own)");
      }
      const RunMode mode = options.in_process    ? RunMode::in_process
                           : !options.virtual_bus ? RunMode::bus
                           : options.realtime     ? RunMode::virtual_bus_realtime
                                                  : RunMode::virtual_bus;
      if (options.check) {
        // What would only matter to a run is refused, naming it.
        for (const char* name : {"--out", "--iface", "--no-emulator", "--fifo-priority", "--no-progress", "--run-dir"}) {
          if (command->count(name) > 0) throw std::invalid_argument(std::string{name} + " does not apply with --check: no run is made");
        }
        if (!options.variants.empty()) {
          exit_status = check_variants(options.experiment, mode, options.sets, options.variants);
        } else {
          const std::string text =
              check_experiment(rig_support::load_yaml_file(options.experiment), options.experiment, mode, options.sets);
          std::fwrite(text.data(), 1, text.size(), stdout);
          std::printf("\n");
          exit_status = 0;
        }
        return;
      }
      rig_run::BusRunOptions bus;
      bus.run_directory = options.run_directory;
      bus.interfaces = options.interfaces;
      bus.lockstep = !options.realtime;
      bus.start_emulator = !options.no_emulator;
      bus.progress = options.no_progress ? rig_run::ProgressDisplay::never : rig_run::ProgressDisplay::automatic;
      bus.rig_executable = std::filesystem::read_symlink("/proc/self/exe");
      bus.bus_script = HANDRIG_BUS_SCRIPT;
      exit_status = run_experiment(options.experiment, options.out, mode, bus,
                                   rig_run::VirtualBusOptions{.realtime = options.realtime, .fifo_priority = options.fifo_priority},
                                   options.sets);
    } catch (const std::exception& error) {
      // Configuration errors name the file and the key; the rest name the file or the call.
      std::fprintf(stderr, "rig run: %s\n", error.what());
      exit_status = 1;
    }
  });
}

}  // namespace handrig::rig_cli

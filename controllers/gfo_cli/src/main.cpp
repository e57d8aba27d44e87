// gfo: solve one grasping-force problem from JSON, or reproduce the paper's comparison.
#include "bench.hpp"
#include "problem_json.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

namespace {

using namespace handrig;

int exit_code(gfo::SolveStatus status) {
  switch (status) {
    case gfo::SolveStatus::optimal: return 0;
    case gfo::SolveStatus::infeasible: return 2;
    case gfo::SolveStatus::max_iterations: return 3;
    case gfo::SolveStatus::invalid_input: return 1;
    case gfo::SolveStatus::numerical_failure: return 4;
  }
  return 4;
}

struct SolveOptions {
  std::string problem_path;
  std::string algorithm{"newton-recursive"};
  std::string representation{"hhm"};
  std::string tolerance{"tight"};
  std::string initial{"auto"};
  std::string dikin_norm{"g"};
  bool history{false};
  int max_iterations{0};
  int repeat{1};
};

int run_solve(const SolveOptions& options) {
  std::string text;
  if (options.problem_path == "-") {
    std::ostringstream buffer;
    buffer << std::cin.rdbuf();
    text = buffer.str();
  } else {
    std::error_code error;
    if (std::filesystem::is_directory(options.problem_path, error)) {
      std::cerr << "gfo: " << options.problem_path << " is a directory, not a problem file\n";
      return 1;
    }
    std::ifstream file(options.problem_path);
    if (!file) {
      std::cerr << "gfo: cannot read " << options.problem_path << "\n";
      return 1;
    }
    std::ostringstream buffer;
    buffer << file.rdbuf();
    text = buffer.str();
  }
  gfo_json::ProblemSpec problem;
  try {
    problem = gfo_json::parse_problem_text(text);
  } catch (const gfo_json::ProblemError& error) {
    std::cerr << "gfo: " << options.problem_path << ": " << error.what() << "\n";
    return 1;
  }
  gfo::SolverSettings settings;
  settings.algorithm = *gfo::algorithm_from_string(options.algorithm);
  settings.stopping = options.tolerance == "paper" ? gfo::StoppingRule::paper : gfo::StoppingRule::tight;
  settings.initial_point = *gfo::initial_point_from_string(options.initial);
  settings.dikin_norm = options.dikin_norm == "spectral" ? gfo::DikinNorm::spectral : gfo::DikinNorm::riemannian;
  settings.record_history = options.history;
  if (settings.algorithm == gfo::Algorithm::dikin_euclidean) settings.max_iterations = 5000;
  if (options.max_iterations > 0) settings.max_iterations = options.max_iterations;
  if (!problem.limits.empty() && settings.algorithm != gfo::Algorithm::interior_point) {
    std::cerr << "gfo: contacts[" << problem.limits.front().contact
              << "].max_normal_force: force limits need --algorithm interior-point\n";
    return 1;
  }
  const gfo::Representation representation =
      options.representation == "bhm" ? gfo::Representation::bhm : gfo::Representation::hhm;
  const std::vector<gfo::ContactModel> models = gfo_json::models_of(problem);
  gfo::Formulation formulation(models, representation);
  const gfo::InputCheck check = formulation.update(problem.contacts, problem.wrench);
  if (!check) {
    std::cerr << "gfo: contacts[" << check.contact_index << "]: " << gfo::describe(check.error) << "\n";
    return 1;
  }
  gfo::Workspace workspace(formulation, settings.record_history ? settings.max_iterations + 1 : 0,
                           static_cast<int>(problem.limits.size()));
  // The first solve of a process pays for cold caches and page faults; --repeat N adds the
  // median and p99 of N further in-process cold solves, the figure a controller would see.
  const auto start = std::chrono::steady_clock::now();
  const gfo::SolveResult result = gfo::solve(formulation, settings, workspace, problem.limits);
  const auto stop = std::chrono::steady_clock::now();
  const double micros = std::chrono::duration<double, std::micro>(stop - start).count();
  nlohmann::json out = gfo_json::result_to_json(problem, formulation, workspace, result, micros, options.history);
  if (options.repeat > 1) {
    std::vector<double> samples;
    samples.reserve(static_cast<std::size_t>(options.repeat));
    gfo::Workspace timing_workspace(formulation, 0, static_cast<int>(problem.limits.size()));
    gfo::SolverSettings timed = settings;
    timed.record_history = false;
    for (int k = 0; k < options.repeat; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      (void)gfo::solve(formulation, timed, timing_workspace, problem.limits);
      samples.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(samples.begin(), samples.end());
    const auto at = [&](double p) {
      return samples[std::min(samples.size() - 1, static_cast<std::size_t>(p * static_cast<double>(samples.size())))];
    };
    out["repeated_solves"] = {{"count", options.repeat}, {"median_us", at(0.5)}, {"p99_us", at(0.99)}};
  }
  std::cout << out.dump(2) << "\n";
  // A verdict other than optimal or infeasible says on stderr, too, what went wrong.
  if (result.status == gfo::SolveStatus::numerical_failure || result.status == gfo::SolveStatus::max_iterations) {
    std::cerr << "gfo: " << gfo::to_string(result.status) << ": " << gfo::describe(result.reason) << "\n";
  }
  return exit_code(result.status);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gfo: real-time grasping-force optimization (Liu, Xu, Li 2004) and its benchmark"};
  app.require_subcommand(1);
  SolveOptions solve_options;
  CLI::App* solve = app.add_subcommand("solve", "solve PROBLEM.json and print one JSON object");
  solve->add_option("problem", solve_options.problem_path, "problem file (JSON), or - for stdin")->required();
  std::vector<std::string> algorithm_names;
  for (const gfo::Algorithm a : gfo::kAllAlgorithms) algorithm_names.emplace_back(gfo::to_string(a));
  std::vector<std::string> initial_point_names;
  for (const gfo::InitialPointMethod m : gfo::kAllInitialPointMethods) initial_point_names.emplace_back(gfo::to_string(m));
  solve->add_option("--algorithm", solve_options.algorithm, "optimization algorithm")
      ->check(CLI::IsMember(algorithm_names));
  solve->add_option("--representation", solve_options.representation, "friction-cone representation")
      ->check(CLI::IsMember({"hhm", "bhm"}));
  solve->add_option("--tolerance", solve_options.tolerance, "stopping rule: tight (d2 < 1e-10) or paper (Table II)")
      ->check(CLI::IsMember({"tight", "paper"}));
  solve->add_option("--initial", solve_options.initial, "initial-point method")
      ->check(CLI::IsMember(initial_point_names));
  solve->add_option("--dikin-norm", solve_options.dikin_norm, "Dikin step normalization (Remark 1)")
      ->check(CLI::IsMember({"g", "spectral"}));
  solve->add_flag("--history", solve_options.history, "include the per-iteration history");
  solve->add_option("--repeat", solve_options.repeat,
                    "also time N further cold solves in this process (median and p99 in repeated_solves)")
      ->check(CLI::Range(1, 1000000));
  solve->add_option("--max-iterations", solve_options.max_iterations, "iteration limit (default 200; 5000 for dikin-euclidean)")
      ->check(CLI::PositiveNumber);

  gfo_cli::BenchOptions bench_options;
  CLI::App* bench = app.add_subcommand("bench", "reproduce the paper's Tables I-III and the scaling in k");
  bench->add_flag("--json", bench_options.json, "print JSON (with the problems) instead of tables");
  bench->add_option("--json-out", bench_options.json_out, "also write the JSON to this file");
  bench->add_option("--repeats", bench_options.repeats, "timed solves per configuration")->check(CLI::PositiveNumber);
  bench->add_option("--seed", bench_options.seed, "seed of the random force-closure grasps");
  bench->add_flag("--compare-cvxopt", bench_options.compare_cvxopt,
                  "also time cvxopt.solvers.cp (Debian's python3-cvxopt) on the same problems");
  bench_options.python = HANDRIG_PYTHON;
  bench_options.cvxopt_script = HANDRIG_CVXOPT_BENCH;

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? 0 : 1;
  }
  if (*solve) return run_solve(solve_options);
  return gfo_cli::run_bench(bench_options);
}

// gfo bench: the paper's comparison (Section VIII-A, Tables I-III) re-run on this machine,
// the warm-started cycle of a time-varying grasp, the growth of the cost with the number of
// contacts, and (on request) the same problems solved by cvxopt.
#include "bench.hpp"

#include "handrig/gfo/solver.hpp"
#include "problem_json.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <map>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>
#include <random>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace handrig::gfo_cli {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// The paper's figures, per solve: Table I is s/1000 solves on a Sun Ultra60, Table II adds the
// Motorola 68040 (s/100 solves), Table III counts iterations.
struct PaperRow {
  double bhm_ms, hhm_ms, sun_ms, m68040_ms;
  int iterations;
};
constexpr PaperRow kPaper[] = {{11.0, 2.0, 2.0, 90.0, 5}, {21.0, 4.0, 4.0, 100.0, 2},
                               {26.0, 3.0, 3.0, 100.0, 6}, {22.0, 3.0, 3.0, 90.0, 2},
                               {5.0, 2.0, 2.0, 90.0, 2}};

gfo::Contact sphere_contact(double radius_m, double u, double v, double mu) {
  gfo::Contact c;
  const Eigen::Vector3d outward(std::cos(u) * std::cos(v), std::cos(u) * std::sin(v), std::sin(u));
  c.position_m = radius_m * outward;
  c.normal = -outward;
  c.mu = mu;
  // Montana's frame of the sphere along the equator: t1 = +z, continuous as contacts move.
  c.has_tangent = true;
  c.tangent = Eigen::Vector3d::UnitZ();
  return c;
}

std::vector<gfo::Contact> paper_contacts(double v_offset) {
  const double pi = std::numbers::pi;
  std::vector<gfo::Contact> contacts;
  for (const double v : {2.0 * pi / 3.0, 0.0, -2.0 * pi / 3.0}) {
    contacts.push_back(sphere_contact(0.110, 0.0, v + v_offset, 0.5));
  }
  return contacts;
}

gfo::Wrench paper_wrench() {
  gfo::Wrench w = gfo::Wrench::Zero();
  w(2) = -5.88;
  return w;
}

struct Timing {
  double median_us{0.0};
  double p99_us{0.0};
  double mean_iterations{0.0};
  int max_iterations{0};
  std::string status{"optimal"};
};

Timing summarize(std::vector<double>& samples, double iteration_sum, int iteration_max, int count,
                 const std::string& status) {
  std::sort(samples.begin(), samples.end());
  Timing t;
  t.median_us = samples[samples.size() / 2];
  t.p99_us = samples[std::min(samples.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(samples.size())))];
  t.mean_iterations = iteration_sum / count;
  t.max_iterations = iteration_max;
  t.status = status;
  return t;
}

gfo::SolverSettings settings_for(gfo::Algorithm algorithm, gfo::StoppingRule rule) {
  gfo::SolverSettings s;
  s.algorithm = algorithm;
  s.stopping = rule;
  if (algorithm == gfo::Algorithm::dikin_euclidean) s.max_iterations = 5000;
  return s;
}

// Cold: every solve from scratch (initial point included). Warm: the contacts alternate between
// two positions 1 mm apart, each solve warm-started from the previous one; only the solve is
// timed (the cycle's update of G and the B_i is reported apart, as `update_us`).
Timing time_solves(const std::vector<gfo::Contact>& a, const std::vector<gfo::Contact>& b,
                   const gfo::Wrench& wrench, gfo::Representation representation,
                   const gfo::SolverSettings& settings, int repeats, bool warm) {
  std::vector<gfo::ContactModel> models;
  for (const gfo::Contact& c : a) models.push_back(c.model);
  gfo::Formulation f(models, representation);
  gfo::Workspace ws(f);
  std::vector<double> samples;
  samples.reserve(static_cast<std::size_t>(repeats));
  double iteration_sum = 0.0;
  int iteration_max = 0;
  std::string status = "optimal";
  (void)f.update(a, wrench);
  (void)gfo::solve(f, settings, ws);
  for (int k = 0; k < repeats; ++k) {
    if (warm) (void)f.update((k % 2 == 0) ? b : a, wrench);
    const auto start = Clock::now();
    const gfo::SolveResult r = warm ? gfo::solve_warm(f, settings, ws) : gfo::solve(f, settings, ws);
    const auto stop = Clock::now();
    samples.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
    iteration_sum += r.iterations;
    iteration_max = std::max(iteration_max, r.iterations);
    if (r.status != gfo::SolveStatus::optimal) status = std::string(gfo::to_string(r.status));
    if (warm && !r.warm_started) status = "not-warm";
  }
  return summarize(samples, iteration_sum, iteration_max, repeats, status);
}

double time_update(const std::vector<gfo::Contact>& a, const std::vector<gfo::Contact>& b,
                   const gfo::Wrench& wrench, gfo::Representation representation, int repeats) {
  std::vector<gfo::ContactModel> models(a.size(), gfo::ContactModel::point_with_friction);
  gfo::Formulation f(models, representation);
  std::vector<double> samples;
  for (int k = 0; k < repeats; ++k) {
    const auto start = Clock::now();
    (void)f.update((k % 2 == 0) ? b : a, wrench);
    samples.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
  }
  std::sort(samples.begin(), samples.end());
  return samples[samples.size() / 2];
}

// A random force-closure grasp of k point contacts on a sphere of 100 mm holding 600 g:
// contacts drawn uniformly on the sphere until the weight can be held (checked by a solve).
std::vector<gfo::Contact> random_grasp(int k, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  for (;;) {
    std::vector<gfo::Contact> contacts;
    for (int i = 0; i < k; ++i) {
      Eigen::Vector3d d(normal(rng), normal(rng), normal(rng));
      d.normalize();
      gfo::Contact c;
      c.position_m = 0.1 * d;
      c.normal = -d;
      c.mu = 0.5;
      contacts.push_back(c);
    }
    std::vector<gfo::ContactModel> models(static_cast<std::size_t>(k), gfo::ContactModel::point_with_friction);
    gfo::Formulation f(models, gfo::Representation::hhm);
    (void)f.update(contacts, paper_wrench());
    gfo::Workspace ws(f);
    if (gfo::solve(f, gfo::SolverSettings{}, ws).status == gfo::SolveStatus::optimal) return contacts;
  }
}

// The same grasp with every contact moved 1 mm (a small rotation of the contact set about z).
std::vector<gfo::Contact> moved(const std::vector<gfo::Contact>& contacts, double radius_m) {
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(1e-3 / radius_m, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<gfo::Contact> out = contacts;
  for (gfo::Contact& c : out) {
    c.position_m = turn * c.position_m;
    c.normal = turn * c.normal;
  }
  return out;
}

json problem_json(const std::vector<gfo::Contact>& contacts, const gfo::Wrench& w) {
  json p;
  for (const gfo::Contact& c : contacts) {
    json jc = {{"position", {c.position_m.x(), c.position_m.y(), c.position_m.z()}},
               {"normal", {c.normal.x(), c.normal.y(), c.normal.z()}},
               {"model", "pcwf"},
               {"mu", c.mu}};
    if (c.has_tangent) jc["tangent"] = {c.tangent.x(), c.tangent.y(), c.tangent.z()};
    p["contacts"].push_back(jc);
  }
  p["wrench"] = std::vector<double>(w.data(), w.data() + 6);
  return p;
}

// The grasps a controller meets when contacts move: k contacts anywhere on a sphere of 30 to
// 100 mm (inward normals tilted up to 0.2 rad), mu 0.3-1.0, point, soft (mu_t 5-20 mm) or mixed
// by grasp, a force of 1-50 N in a random direction and a torque up to half the force times the
// radius. Kept when the interior-point or the dual method certifies an optimum (so the grasp has
// one, whatever the algorithm under test does with it).
std::vector<gfo::Contact> random_user_grasp(int k, int index, gfo::Wrench& wrench, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto direction = [&] { return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized(); };
  for (;;) {
    const double radius = 0.03 + 0.07 * unit(rng);
    std::vector<gfo::Contact> contacts;
    for (int i = 0; i < k; ++i) {
      gfo::Contact c;
      const Eigen::Vector3d d = direction();
      c.position_m = radius * d;
      const Eigen::Vector3d tilt = direction().cross(d);
      c.normal = Eigen::AngleAxisd(0.2 * unit(rng), tilt.normalized()) * (-d);
      const int mix = index % 3;
      c.model = (mix == 1 || (mix == 2 && i % 2 == 1)) ? gfo::ContactModel::soft_finger : gfo::ContactModel::point_with_friction;
      c.mu = 0.3 + 0.7 * unit(rng);
      c.mu_torsion_m = 0.005 + 0.015 * unit(rng);
      contacts.push_back(c);
    }
    wrench.head<3>() = (1.0 + 49.0 * unit(rng)) * direction();
    wrench.tail<3>() = 0.5 * radius * wrench.head<3>().norm() * unit(rng) * direction();
    std::vector<gfo::ContactModel> models;
    for (const gfo::Contact& c : contacts) models.push_back(c.model);
    gfo::Formulation f(models, gfo::Representation::hhm);
    if (!f.update(contacts, wrench)) continue;
    gfo::Workspace ws(f);
    for (const gfo::Algorithm judge : {gfo::Algorithm::interior_point, gfo::Algorithm::dual_newton}) {
      gfo::SolverSettings s;
      s.algorithm = judge;
      if (gfo::solve(f, s, ws).status == gfo::SolveStatus::optimal) return contacts;
    }
  }
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

// Cold solves on random grasps: per grasp the median of `reps` repeated cold solves in this
// process (the workspace made once); over the grasps p50 and p99 of those medians, the share
// that ended optimal, and the mean iterations. With the default settings, also the initial point
// alone (a solve with max_iterations = 0: the initial point and the first evaluation).
json random_cold_table(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  json table = json::array();
  for (const int k : {3, 5, 10, 20, 50, 100}) {
    const int grasps = k <= 10 ? 200 : (k <= 20 ? 50 : 20);
    const int reps = k <= 20 ? 10 : 3;
    std::vector<std::vector<gfo::Contact>> sample;
    std::vector<gfo::Wrench> wrenches;
    for (int g = 0; g < grasps; ++g) {
      gfo::Wrench w;
      sample.push_back(random_user_grasp(k, g, w, rng));
      wrenches.push_back(w);
    }
    json entry = {{"contacts", k}, {"grasps", grasps}, {"repeats_per_grasp", reps}};
    // Which initial-point method found the point, per grasp (auto: dual, centre-ray or han-blocks).
    std::map<std::string, int> methods_ran;
    auto time_cold = [&](const gfo::SolverSettings& s, std::vector<double>& medians, int& optimal, double& iterations,
                         double& initial_iterations, double& inner_iterations) {
      methods_ran.clear();
      for (int g = 0; g < grasps; ++g) {
        std::vector<gfo::ContactModel> models;
        for (const gfo::Contact& c : sample[static_cast<std::size_t>(g)]) models.push_back(c.model);
        gfo::Formulation f(models, gfo::Representation::hhm);
        (void)f.update(sample[static_cast<std::size_t>(g)], wrenches[static_cast<std::size_t>(g)]);
        gfo::Workspace ws(f);
        std::vector<double> times;
        gfo::SolveResult r;
        for (int rep = 0; rep < reps; ++rep) {
          const auto start = Clock::now();
          r = gfo::solve(f, s, ws);
          times.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
          if (rep == 0 && r.initial_point_method.has_value()) ++methods_ran[std::string(gfo::to_string(*r.initial_point_method))];
        }
        medians.push_back(percentile(times, 0.5));
        optimal += r.status == gfo::SolveStatus::optimal ? 1 : 0;
        iterations += r.iterations;
        initial_iterations += r.initial_point_iterations;
        inner_iterations += r.inner_iterations;
      }
      iterations /= grasps;
      initial_iterations /= grasps;
      inner_iterations /= grasps;
    };
    for (const gfo::Algorithm algorithm : gfo::kAllAlgorithms) {
      const gfo::SolverSettings s = settings_for(algorithm, gfo::StoppingRule::tight);
      std::vector<double> medians;
      int optimal = 0;
      double iterations = 0.0, initial_iterations = 0.0, inner_iterations = 0.0;
      time_cold(s, medians, optimal, iterations, initial_iterations, inner_iterations);
      entry[std::string(gfo::to_string(algorithm))] = {
          {"p50_us", percentile(medians, 0.5)}, {"p99_us", percentile(medians, 0.99)},
          {"optimal_share", static_cast<double>(optimal) / grasps}, {"mean_iterations", iterations},
          {"mean_inner_iterations", inner_iterations}, {"mean_initial_iterations", initial_iterations}};
    }
    for (const gfo::InitialPointMethod method : {gfo::InitialPointMethod::automatic, gfo::InitialPointMethod::dual,
                                                 gfo::InitialPointMethod::han_blocks, gfo::InitialPointMethod::han}) {
      gfo::SolverSettings s;
      s.initial_point = method;
      s.max_iterations = 0;
      std::vector<double> medians;
      int optimal = 0;
      double iterations = 0.0, initial_iterations = 0.0, inner_iterations = 0.0;
      time_cold(s, medians, optimal, iterations, initial_iterations, inner_iterations);
      json& point = entry["initial_point_" + std::string(gfo::to_string(method))];
      point = {{"p50_us", percentile(medians, 0.5)}, {"p99_us", percentile(medians, 0.99)},
               {"mean_iterations", initial_iterations}};
      // Those of `dual` and `han-blocks` count the grasps where the method alone found a point.
      point["found_by"] = methods_ran;
    }
    table.push_back(entry);
  }
  return table;
}

std::string cpu_model() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

json timing_json(const Timing& t) {
  return {{"median_us", t.median_us}, {"p99_us", t.p99_us}, {"mean_iterations", t.mean_iterations},
          {"max_iterations", t.max_iterations}, {"status", t.status}};
}

json run_cvxopt(const BenchOptions& options, const json& problems) {
  char path[] = "/tmp/gfo-bench-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return json();
  close(fd);
  std::ofstream(path) << problems.dump();
  const std::string command = options.python + " " + options.cvxopt_script + " " + path +
                              " --repeats 20 --representation both 2>/dev/null";
  std::string output;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buffer[4096];
    std::size_t n = 0;
    while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, n);
    pclose(pipe);
  }
  std::remove(path);
  try {
    return json::parse(output);
  } catch (const json::exception&) {
    std::cerr << "gfo bench: the cvxopt comparison did not run (" << command << ")\n";
    return json();
  }
}

}  // namespace

int run_bench(const BenchOptions& options) {
  const int repeats = options.repeats;
  const std::vector<gfo::Contact> paper = paper_contacts(0.0);
  const std::vector<gfo::Contact> paper_moved = paper_contacts(1e-3 / 0.110);
  const gfo::Wrench wrench = paper_wrench();
  json out;
  out["machine"] = {{"cpu", cpu_model()}, {"hardware_threads", std::thread::hardware_concurrency()}};
  out["repeats"] = repeats;
  out["problem"] = "paper Section VIII-A: R = 110 mm, mu = 0.5, alpha_o = (0, 2pi/3), (0, 0), (0, -2pi/3), f_o = (0, 0, -5.88, 0, 0, 0) N, C = I, pcwf";
  json rows = json::array();
  for (const gfo::Algorithm algorithm : gfo::kAllAlgorithms) {
    for (const gfo::Representation representation : {gfo::Representation::bhm, gfo::Representation::hhm}) {
      for (const gfo::StoppingRule rule : {gfo::StoppingRule::tight, gfo::StoppingRule::paper}) {
        const gfo::SolverSettings s = settings_for(algorithm, rule);
        const Timing cold = time_solves(paper, paper_moved, wrench, representation, s, repeats, false);
        const Timing warm = time_solves(paper, paper_moved, wrench, representation, s, repeats, true);
        rows.push_back({{"algorithm", gfo::to_string(algorithm)},
                        {"representation", gfo::to_string(representation)},
                        {"tolerance", rule == gfo::StoppingRule::tight ? "tight" : "paper"},
                        {"cold", timing_json(cold)},
                        {"warm", timing_json(warm)}});
      }
    }
  }
  out["paper_problem"] = rows;
  out["update_us"] = {{"hhm", time_update(paper, paper_moved, wrench, gfo::Representation::hhm, repeats)},
                      {"bhm", time_update(paper, paper_moved, wrench, gfo::Representation::bhm, repeats)}};

  std::mt19937_64 rng(options.seed);
  json scaling = json::array();
  json problems = json::array();
  problems.push_back({{"name", "paper"}, {"problem", problem_json(paper, wrench)}});
  for (const int k : {3, 5, 10, 20, 50}) {
    const std::vector<gfo::Contact> grasp = random_grasp(k, rng);
    const std::vector<gfo::Contact> grasp_moved = moved(grasp, 0.1);
    problems.push_back({{"name", "random-k" + std::to_string(k)}, {"problem", problem_json(grasp, wrench)}});
    const int n = std::max(50, repeats / (k >= 20 ? 10 : 2));
    json entry = {{"contacts", k}};
    for (const gfo::Algorithm algorithm : gfo::kAllAlgorithms) {
      const gfo::SolverSettings s = settings_for(algorithm, gfo::StoppingRule::tight);
      entry[std::string(gfo::to_string(algorithm))] = {
          {"cold", timing_json(time_solves(grasp, grasp_moved, wrench, gfo::Representation::hhm, s, n, false))},
          {"warm", timing_json(time_solves(grasp, grasp_moved, wrench, gfo::Representation::hhm, s, n, true))}};
    }
    scaling.push_back(entry);
  }
  out["scaling"] = scaling;
  out["random_cold"] = random_cold_table(options.seed);
  out["problems"] = problems;
  if (options.compare_cvxopt) out["cvxopt"] = run_cvxopt(options, {{"problems", problems}});

  if (options.json) {
    std::cout << out.dump(1) << "\n";
    return 0;
  }
  if (!options.json_out.empty()) std::ofstream(options.json_out) << out.dump(1) << "\n";
  auto find = [&](const std::string& a, const char* rep, const char* tol) -> const json& {
    for (const json& r : out["paper_problem"]) {
      if (r["algorithm"] == a && r["representation"] == rep && r["tolerance"] == tol) return r;
    }
    throw std::logic_error("missing bench row");
  };
  std::printf("gfo bench: %s\n", out["problem"].get<std::string>().c_str());
  std::printf("machine: %s, %u hardware threads; %d timed solves per entry; times per solve\n\n",
              out["machine"]["cpu"].get<std::string>().c_str(), std::thread::hardware_concurrency(), repeats);
  std::printf("Table I: time per solve by representation, paper tolerance, cold start (initial point included)\n");
  std::printf("%-18s %22s %22s   %-24s\n", "algorithm", "BHM median/p99 [us]", "HHM median/p99 [us]", "paper BHM/HHM (Ultra60)");
  for (std::size_t i = 0; i < 6; ++i) {
    const std::string a(gfo::to_string(gfo::kAllAlgorithms[i]));
    const json& b = find(a, "bhm", "paper")["cold"];
    const json& h = find(a, "hhm", "paper")["cold"];
    char paper_text[64] = "(not in the paper)";
    if (i < 5) std::snprintf(paper_text, sizeof paper_text, "%.0f ms / %.0f ms", kPaper[i].bhm_ms, kPaper[i].hhm_ms);
    std::printf("%-18s %10.2f / %9.2f %10.2f / %9.2f   %s\n", a.c_str(), b["median_us"].get<double>(),
                b["p99_us"].get<double>(), h["median_us"].get<double>(), h["p99_us"].get<double>(), paper_text);
  }
  std::printf("\nTable II: HHM, time per solve by tolerance, cold / warm-started after a 1 mm move\n");
  std::printf("%-18s %26s %26s   %-26s\n", "algorithm", "paper tol. cold / warm", "tight cold / warm", "paper: Ultra60 / 68040");
  for (std::size_t i = 0; i < 6; ++i) {
    const std::string a(gfo::to_string(gfo::kAllAlgorithms[i]));
    const json& p = find(a, "hhm", "paper");
    const json& t = find(a, "hhm", "tight");
    char paper_text[64] = "(not in the paper)";
    if (i < 5) std::snprintf(paper_text, sizeof paper_text, "%.0f ms / %.0f ms", kPaper[i].sun_ms, kPaper[i].m68040_ms);
    std::printf("%-18s %12.2f / %9.2f us %12.2f / %9.2f us   %s\n", a.c_str(), p["cold"]["median_us"].get<double>(),
                p["warm"]["median_us"].get<double>(), t["cold"]["median_us"].get<double>(),
                t["warm"]["median_us"].get<double>(), paper_text);
  }
  std::printf("\nTable III: iterations, HHM (BHM), cold start [warm start]\n");
  std::printf("%-18s %20s %20s   %s\n", "algorithm", "paper tolerance", "tight (d2 < 1e-10)", "paper's Table III");
  for (std::size_t i = 0; i < 6; ++i) {
    const std::string a(gfo::to_string(gfo::kAllAlgorithms[i]));
    auto it = [&](const char* rep, const char* tol, const char* mode) {
      return find(a, rep, tol)[mode]["max_iterations"].get<int>();
    };
    char paper_text[16] = "-";
    if (i < 5) std::snprintf(paper_text, sizeof paper_text, "%d", kPaper[i].iterations);
    std::printf("%-18s %6d (%3d) [%3d] %6d (%3d) [%3d]   %s\n", a.c_str(), it("hhm", "paper", "cold"),
                it("bhm", "paper", "cold"), it("hhm", "paper", "warm"), it("hhm", "tight", "cold"),
                it("bhm", "tight", "cold"), it("hhm", "tight", "warm"), paper_text);
  }
  std::printf("\nper-cycle update of G, the cone maps and the orthonormalized B_i: %.2f us (HHM), %.2f us (BHM)\n",
              out["update_us"]["hhm"].get<double>(), out["update_us"]["bhm"].get<double>());
  std::printf("\nScaling with the number of contacts (random force-closure grasps, HHM, tight): median us cold / warm\n");
  std::printf("%-4s", "k");
  for (const gfo::Algorithm a : gfo::kAllAlgorithms) std::printf(" %22s", std::string(gfo::to_string(a)).c_str());
  std::printf("\n");
  for (const json& e : out["scaling"]) {
    std::printf("%-4d", e["contacts"].get<int>());
    for (const gfo::Algorithm a : gfo::kAllAlgorithms) {
      const json& v = e[std::string(gfo::to_string(a))];
      std::printf(" %10.2f / %9.2f", v["cold"]["median_us"].get<double>(), v["warm"]["median_us"].get<double>());
    }
    std::printf("\n");
  }
  std::printf("\nCold solves on random grasps (random_user_grasp, seed %llu; HHM, tight, default initial point):\n"
              "p50 / p99 over the grasps of each grasp's median in-process cold solve [us], share optimal, mean iterations\n"
              "(interior-point: centrings; its Newton steps in the last column, 'ip newton')\n",
              static_cast<unsigned long long>(options.seed));
  std::printf("%-4s %-7s", "k", "grasps");
  for (const gfo::Algorithm a : gfo::kAllAlgorithms) std::printf(" %27s", std::string(gfo::to_string(a)).c_str());
  for (const char* m : {"auto", "dual", "han-blocks", "han"}) std::printf(" %26s", (std::string("init ") + m + " p50/p99 (iter)").c_str());
  std::printf(" %10s\n", "ip newton");
  for (const json& e : out["random_cold"]) {
    std::printf("%-4d %-7d", e["contacts"].get<int>(), e["grasps"].get<int>());
    for (const gfo::Algorithm a : gfo::kAllAlgorithms) {
      const json& v = e[std::string(gfo::to_string(a))];
      std::printf(" %7.1f / %7.1f %3.0f%% %4.0f", v["p50_us"].get<double>(), v["p99_us"].get<double>(),
                  100.0 * v["optimal_share"].get<double>(), v["mean_iterations"].get<double>());
    }
    for (const char* m : {"initial_point_auto", "initial_point_dual", "initial_point_han-blocks", "initial_point_han"}) {
      const json& v = e[m];
      std::printf(" %9.1f / %7.1f (%5.1f)", v["p50_us"].get<double>(), v["p99_us"].get<double>(),
                  v["mean_iterations"].get<double>());
    }
    std::printf(" %10.1f", e["interior-point"]["mean_inner_iterations"].get<double>());
    std::printf("   auto found by:");
    for (const auto& [method, count] : e["initial_point_auto"]["found_by"].items()) {
      std::printf(" %s %d", method.c_str(), count.get<int>());
    }
    std::printf("\n");
  }
  if (options.compare_cvxopt && out["cvxopt"].is_object()) {
    std::printf("\nA generic convex solver on the same problems: cvxopt.solvers.cp (phase I by cvxopt.solvers.sdp), median us\n");
    std::printf("%-12s %-4s %14s %14s %16s %16s %12s\n", "problem", "rep", "cvxopt sdp+cp", "cvxopt cp", "newton-recursive", "dual-newton", "(sdp+cp)/dual");
    for (const json& r : out["cvxopt"]["results"]) {
      const std::string name = r["name"];
      const std::string rep = r["representation"];
      if (!r.contains("cp")) {
        std::printf("%-12s %-4s %14s  (%s)\n", name.c_str(), rep.c_str(), "cvxopt failed",
                    r.value("error", std::string("no result")).c_str());
        continue;
      }
      const double cp = r["cp"]["median_us"];
      const double total = cp + r["phase1"]["median_us"].get<double>();
      double ours_nr = 0.0, ours_dual = 0.0;
      if (name == "paper") {
        ours_nr = find("newton-recursive", rep.c_str(), "tight")["cold"]["median_us"];
        ours_dual = find("dual-newton", rep.c_str(), "tight")["cold"]["median_us"];
      } else if (rep == "hhm") {
        for (const json& e : out["scaling"]) {
          if ("random-k" + std::to_string(e["contacts"].get<int>()) == name) {
            ours_nr = e["newton-recursive"]["cold"]["median_us"];
            ours_dual = e["dual-newton"]["cold"]["median_us"];
          }
        }
      }
      if (ours_nr == 0.0) continue;
      std::printf("%-12s %-4s %14.1f %14.1f %16.2f %16.2f %12.0fx\n", name.c_str(), rep.c_str(), total, cp, ours_nr,
                  ours_dual, total / ours_dual);
    }
  }
  return 0;
}

}  // namespace handrig::gfo_cli

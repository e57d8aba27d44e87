// The optimizer's cycle piece by piece on the paper's problem: the per-cycle update, a cold
// solve (initial point included) and a warm solve after a 1 mm move, per algorithm.
#include "handrig/gfo/solver.hpp"
#include "test_problems.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace handrig::gfo;

std::vector<Contact> contacts_with_tangent(double v_offset) {
  std::vector<Contact> contacts = test_grasps::paper_contacts(0.110, v_offset);
  for (Contact& c : contacts) {
    c.has_tangent = true;
    c.tangent = Eigen::Vector3d::UnitZ();
  }
  return contacts;
}

void Update(benchmark::State& state) {
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, static_cast<Representation>(state.range(0)));
  const auto a = contacts_with_tangent(0.0);
  const auto b = contacts_with_tangent(1e-3 / 0.110);
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(f.update((++k % 2) ? a : b, test_grasps::paper_wrench()));
}
BENCHMARK(Update)->Arg(0)->Arg(1);

void Solve(benchmark::State& state) {
  const std::vector<ContactModel> models(3, ContactModel::point_with_friction);
  Formulation f(models, static_cast<Representation>(state.range(1)));
  SolverSettings s;
  s.algorithm = static_cast<Algorithm>(state.range(0));
  s.max_iterations = 5000;
  const bool warm = state.range(2) != 0;
  Workspace ws(f);
  const auto a = contacts_with_tangent(0.0);
  const auto b = contacts_with_tangent(1e-3 / 0.110);
  (void)f.update(a, test_grasps::paper_wrench());
  (void)solve(f, s, ws);
  int k = 0;
  for (auto _ : state) {
    if (warm) {
      state.PauseTiming();
      (void)f.update((++k % 2) ? b : a, test_grasps::paper_wrench());
      state.ResumeTiming();
      benchmark::DoNotOptimize(solve_warm(f, s, ws));
    } else {
      benchmark::DoNotOptimize(solve(f, s, ws));
    }
  }
  state.SetLabel(std::string(to_string(s.algorithm)) + (warm ? " warm" : " cold"));
}
BENCHMARK(Solve)->ArgsProduct({{0, 1, 2, 3, 4, 5}, {0, 1}, {0, 1}});

}  // namespace

BENCHMARK_MAIN();

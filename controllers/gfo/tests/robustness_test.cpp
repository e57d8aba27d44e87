// No false answer: every `optimal` is checked here against quantities computed from the forces
// alone (G x = w with the grasp map built from the contacts, the cone margins and Phi from the
// cones' closed-form determinants), on the inputs found to go wrong (data/repro, from
// ../shared/repro/gfo) and on a seeded random sample like the one that found them.
#include "handrig/gfo/solver.hpp"
#include "problem_json.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>

namespace {

using namespace handrig;

gfo_json::ProblemSpec load(const std::string& name) {
  std::ifstream file(std::string(GFO_TEST_DATA) + "/repro/" + name);
  std::stringstream text;
  text << file.rdbuf();
  return gfo_json::parse_problem_text(text.str());
}

// The contact frame [t1 t2 n] as docs/gfo.md defines it, written out again here.
Eigen::Matrix3d frame_of(const gfo::Contact& c) {
  const Eigen::Vector3d n = (c.normal / c.normal.cwiseAbs().maxCoeff()).normalized();
  Eigen::Vector3d seed;
  if (c.has_tangent) {
    seed = c.tangent;
  } else {
    Eigen::Index axis = 0;
    n.cwiseAbs().minCoeff(&axis);
    seed = Eigen::Vector3d::Unit(axis);
  }
  const Eigen::Vector3d t1 = (seed - seed.dot(n) * n).normalized();
  Eigen::Matrix3d r;
  r << t1, n.cross(t1), n;
  return r;
}

struct Verified {
  bool inside{false};        // strictly inside every cone
  double residual{0.0};      // ||G x - w|| / max(1, ||w||)
  double objective{0.0};     // Phi from the closed-form determinants
};

// x: stacked contact-frame components. Phi_i = c tr P_i - log det P_i, with (HHM) the 2x2 real
// or Hermitian block: tr = 2 mu x3 or 2 x3, det = mu^2 x3^2 - |xt|^2 or x3^2 - |xt|^2/mu^2 -
// x4^2/mu_t^2; (BHM) Q of eq. (4) or (5): tr = 3 mu x3 or 4 x3, det = mu x3 (mu^2 x3^2 - |xt|^2)
// or x3^2 (x3^2 - |xt|^2/mu^2 - x4^2/mu_t^2).
Verified verify(const gfo_json::ProblemSpec& p, gfo::Representation rep, const Eigen::VectorXd& x) {
  Verified v;
  v.inside = true;
  gfo::Wrench exerted = gfo::Wrench::Zero();
  int offset = 0;
  for (const gfo::Contact& c : p.contacts) {
    const bool soft = c.model == gfo::ContactModel::soft_finger;
    const Eigen::Vector3d xi = x.segment<3>(offset);
    const double x4 = soft ? x(offset + 3) : 0.0;
    const Eigen::Matrix3d r = frame_of(c);
    const Eigen::Vector3d force = r * xi;
    exerted.head<3>() += force;
    exerted.tail<3>() += c.position_m.cross(force) + x4 * r.col(2);
    const double t2 = xi(0) * xi(0) + xi(1) * xi(1);
    double trace = 0.0;
    double det = 0.0;
    if (!soft) {
      const double cone = c.mu * c.mu * xi(2) * xi(2) - t2;
      v.inside = v.inside && xi(2) > 0.0 && cone > 0.0;
      trace = rep == gfo::Representation::hhm ? 2.0 * c.mu * xi(2) : 3.0 * c.mu * xi(2);
      det = rep == gfo::Representation::hhm ? cone : c.mu * xi(2) * cone;
    } else {
      const double cone = xi(2) * xi(2) - t2 / (c.mu * c.mu) - x4 * x4 / (c.mu_torsion_m * c.mu_torsion_m);
      v.inside = v.inside && xi(2) > 0.0 && cone > 0.0;
      trace = rep == gfo::Representation::hhm ? 2.0 * xi(2) : 4.0 * xi(2);
      det = rep == gfo::Representation::hhm ? cone : xi(2) * xi(2) * cone;
    }
    v.objective += c.cost_weight * trace - std::log(det);
    offset += soft ? 4 : 3;
  }
  v.residual = (exerted - p.wrench).norm() / std::max(1.0, p.wrench.norm());
  return v;
}

struct Answer {
  gfo::SolveResult result;
  Eigen::VectorXd forces;
};

Answer solve(const gfo_json::ProblemSpec& p, gfo::Algorithm algorithm, gfo::Representation rep) {
  gfo::Formulation f(gfo_json::models_of(p), rep);
  EXPECT_TRUE(f.update(p.contacts, p.wrench));
  gfo::Workspace ws(f);
  gfo::SolverSettings s;
  s.algorithm = algorithm;
  if (algorithm == gfo::Algorithm::dikin_euclidean) s.max_iterations = 5000;
  Answer a{gfo::solve(f, s, ws), ws.forces()};
  return a;
}

// Every answer of the six algorithms on one problem: an `optimal` one is verified and agrees with
// the best verified objective; any other verdict names its reason. Returns the answers.
std::vector<Answer> check_all(const gfo_json::ProblemSpec& p, gfo::Representation rep, const std::string& what) {
  std::vector<Answer> answers;
  double best = std::numeric_limits<double>::infinity();
  for (const gfo::Algorithm a : gfo::kAllAlgorithms) {
    answers.push_back(solve(p, a, rep));
    const Answer& ans = answers.back();
    SCOPED_TRACE(what + " " + std::string(gfo::to_string(a)));
    if (ans.result.status == gfo::SolveStatus::optimal) {
      const Verified v = verify(p, rep, ans.forces);
      EXPECT_TRUE(v.inside);
      EXPECT_LT(v.residual, 1e-7);
      EXPECT_NEAR(v.objective, ans.result.objective, 1e-7 * std::max(1.0, std::abs(v.objective)));
      EXPECT_LE(ans.result.duality_gap, 1e-9 * std::max(1.0, std::abs(ans.result.objective)));
      if (v.inside && v.residual < 1e-7) best = std::min(best, v.objective);
    } else {
      EXPECT_NE(ans.result.reason, gfo::SolveReason::none) << gfo::to_string(ans.result.status);
    }
  }
  for (std::size_t i = 0; i < answers.size(); ++i) {
    if (answers[i].result.status != gfo::SolveStatus::optimal) continue;
    EXPECT_LE(answers[i].result.objective - best, 1e-6 * std::max(1.0, std::abs(best)))
        << what << " " << gfo::to_string(gfo::kAllAlgorithms[i]) << ": optimal above the best verified optimum";
  }
  return answers;
}

int count(const std::vector<Answer>& answers, gfo::SolveStatus status) {
  int n = 0;
  for (const Answer& a : answers) n += a.result.status == status ? 1 : 0;
  return n;
}

double objective_of(const std::vector<Answer>& answers, gfo::Algorithm algorithm) {
  for (std::size_t i = 0; i < answers.size(); ++i) {
    if (gfo::kAllAlgorithms[i] == algorithm) return answers[i].result.objective;
  }
  return 0.0;
}

// ../shared/repro/gfo: dikin-euclidean said `optimal` at 8.12e7 where the optimum is 3439.41
// (dikin-riemannian, interior-point, dual-newton and an independent solver agree).
TEST(Repro, DikinEuclideanFalseOptimal_NoLongerClaimedOptimal) {
  const auto answers = check_all(load("dikin-euclidean-false-optimal-23600x.json"), gfo::Representation::hhm, "23600x");
  for (std::size_t i = 0; i < answers.size(); ++i) {
    if (answers[i].result.status == gfo::SolveStatus::optimal) {
      EXPECT_NEAR(answers[i].result.objective, 3439.41123, 1e-3) << gfo::to_string(gfo::kAllAlgorithms[i]);
    }
  }
  EXPECT_EQ(answers[static_cast<std::size_t>(gfo::Algorithm::dual_newton)].result.status, gfo::SolveStatus::optimal);
}

// newton-recursive said `optimal` at 1.76e9 after one iteration; interior-point finds 1.08e7.
TEST(Repro, NewtonRecursiveFalseOptimal_NoLongerClaimedOptimal) {
  const auto answers = check_all(load("newton-recursive-false-optimal-163x.json"), gfo::Representation::hhm, "163x");
  EXPECT_GE(count(answers, gfo::SolveStatus::optimal), 1);
  for (std::size_t i = 0; i < answers.size(); ++i) {
    if (answers[i].result.status == gfo::SolveStatus::optimal) {
      EXPECT_NEAR(answers[i].result.objective, 1.08e7, 0.01e7) << gfo::to_string(gfo::kAllAlgorithms[i]);
    }
  }
}

// A plain three-finger grasp holding 38.5 N (the dual: cone margins 82.8, 0.29, 0.065 N).
TEST(Repro, ThreeFingerGravityGrasp_SolvedOrFailingWithAReason) {
  const auto answers = check_all(load("gravity-3contacts-primal-numerical-failure.json"), gfo::Representation::hhm, "gravity");
  EXPECT_EQ(answers[static_cast<std::size_t>(gfo::Algorithm::dual_newton)].result.status, gfo::SolveStatus::optimal);
  EXPECT_EQ(answers[static_cast<std::size_t>(gfo::Algorithm::newton_recursive)].result.status, gfo::SolveStatus::optimal);
  EXPECT_NEAR(objective_of(answers, gfo::Algorithm::dual_newton), objective_of(answers, gfo::Algorithm::newton_recursive), 1e-6);
}

// The paper's grasp with contact 1's normal written as [-1e300, 0, 0]: the same direction as
// [-1, 0, 0], so the paper's optimum 12.3605 (gfo_reference_cases.json, "paper").
TEST(Repro, NormalOfLength1e300_IsTheUnitNormal) {
  const auto answers = check_all(load("normal-1e300-false-infeasible.json"), gfo::Representation::hhm, "1e300");
  for (std::size_t i = 0; i < answers.size(); ++i) {
    EXPECT_EQ(answers[i].result.status, gfo::SolveStatus::optimal) << gfo::to_string(gfo::kAllAlgorithms[i]);
    EXPECT_NEAR(answers[i].result.objective, 12.360549303417, 1e-9);
  }
}

// Five contacts and zero wrench. The issue took interior-point's `optimal` (298.24) for the
// optimum; it is not one: no internal force lies strictly inside every cone. Two independent
// checks say so: the numpy/cvxopt reference (tests/reference/gfo_reference.py, cvxopt's SDP
// phase I) answers infeasible, and cvxopt.solvers.socp maximizing the smallest cone margin
// mu x3 - |xt| over G x = 0 with the normal forces summing to 1 finds -0.00464 N. The old
// answer was a point at 1e-12 N whose margin (2.8e-14) was below the rounding of G x = 0.
TEST(Repro, ZeroWrenchSquezeWithoutAdmissibleForce_NeverOptimal) {
  const auto answers = check_all(load("zero-wrench-numerical-failure.json"), gfo::Representation::hhm, "zero wrench");
  EXPECT_EQ(count(answers, gfo::SolveStatus::optimal), 0);
  EXPECT_GE(count(answers, gfo::SolveStatus::infeasible), 5);
}

// Random problems like those that found the cases above: 2-12 contacts, point, soft and mixed,
// wrenches of 0 and of 1e-3 to 1e6 N (torques to match), both representations, all six
// algorithms. Asserted: no false `optimal`, every `optimal` verified, every other verdict with a
// reason. Printed: how often each status came out and how often no algorithm verified an optimum.
TEST(RandomProblems, EveryOptimalAnswerIsVerifiedAndNoneIsFalse) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto direction = [&] { return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized(); };
  std::map<std::string, int> statuses;
  int problems = 0;
  int unsolved = 0;
  for (int trial = 0; trial < 200; ++trial) {
    gfo_json::ProblemSpec p;
    const int k = 2 + static_cast<int>(unit(rng) * 11.0);
    const int mix = trial % 3;  // 0 pcwf, 1 soft, 2 mixed
    const double radius = 0.02 + 0.18 * unit(rng);
    for (int i = 0; i < k; ++i) {
      gfo::Contact c;
      const Eigen::Vector3d d = direction();
      c.position_m = radius * d;
      c.normal = (-d + 0.3 * direction()).normalized();
      c.model = (mix == 1 || (mix == 2 && i % 2 == 1)) ? gfo::ContactModel::soft_finger : gfo::ContactModel::point_with_friction;
      c.mu = 0.1 + 1.9 * unit(rng);
      c.mu_torsion_m = 0.001 + 0.03 * unit(rng);
      p.contacts.push_back(c);
    }
    const double magnitude = trial % 8 == 0 ? 0.0 : std::pow(10.0, -3.0 + 9.0 * unit(rng));
    p.wrench.head<3>() = magnitude * direction();
    p.wrench.tail<3>() = magnitude * radius * unit(rng) * direction();
    for (const gfo::Representation rep : {gfo::Representation::hhm, gfo::Representation::bhm}) {
      const auto answers = check_all(p, rep, "trial " + std::to_string(trial) + " " + std::string(gfo::to_string(rep)));
      ++problems;
      for (std::size_t i = 0; i < answers.size(); ++i) {
        ++statuses[std::string(gfo::to_string(gfo::kAllAlgorithms[i])) + ":" +
                   std::string(gfo::to_string(answers[i].result.status))];
      }
      if (count(answers, gfo::SolveStatus::optimal) == 0 && count(answers, gfo::SolveStatus::infeasible) == 0) ++unsolved;
    }
    if (HasFailure()) break;
  }
  std::cout << "random problems: " << problems << " (x 6 algorithms);";
  for (const auto& [status, n] : statuses) std::cout << " " << status << " " << n;
  std::cout << "; no verdict from any algorithm: " << unsolved << "\n";
}

}  // namespace

#include "handrig/manipulation/contact_state.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace handrig::manipulation {

TactileEstimator::TactileEstimator(const hand_description::TactileLayout& layout, const TactileEstimatorConfig& config)
    : layout_{layout}, config_{config}, chart_{SphereChart::fingertip(layout.fingertip_radius_m)} {
  if (!(config.pascal_per_count > 0.0))
    throw std::invalid_argument{"TactileEstimatorConfig: pascal_per_count must be > 0"};
  if (!(config.threshold_counts >= 0.0))
    throw std::invalid_argument{"TactileEstimatorConfig: threshold_counts must be >= 0"};
  if (!(config.window_rad > 0.0)) throw std::invalid_argument{"TactileEstimatorConfig: window_rad must be > 0"};
  if (config.min_taxels < 1) throw std::invalid_argument{"TactileEstimatorConfig: min_taxels must be >= 1"};
  cos_window_ = std::cos(config.window_rad);
}

TactileEstimate TactileEstimator::estimate(const hand_description::TactileImage& image) const noexcept {
  TactileEstimate out{};
  // The strongest 3x3 neighbourhood (a lone stuck taxel has no support around it).
  constexpr int rows{static_cast<int>(hand_description::kTactileRows)};
  constexpr int cols{static_cast<int>(hand_description::kTactileCols)};
  auto code_at = [&](int row, int col) {
    if (row < 0 || col < 0 || row >= rows || col >= cols) return 0.0;
    const double c{static_cast<double>(image[static_cast<std::size_t>(row * cols + col)])};
    return c > config_.threshold_counts ? c - config_.threshold_counts : 0.0;
  };
  double best{0.0};
  int best_row{0};
  int best_col{0};
  for (int row{0}; row < rows; ++row) {
    for (int col{0}; col < cols; ++col) {
      if (code_at(row, col) <= 0.0) continue;
      double sum{0.0};
      for (int dr{-1}; dr <= 1; ++dr)
        for (int dc{-1}; dc <= 1; ++dc) sum += code_at(row + dr, col + dc);
      if (sum > best) {
        best = sum;
        best_row = row;
        best_col = col;
      }
    }
  }
  if (!(best > 0.0)) return out;
  const double r{layout_.fingertip_radius_m};
  // Two passes: a window around the strongest neighbourhood, then one around the first centroid.
  Vec3 centre{layout_.positions_t_m[static_cast<std::size_t>(best_row * cols + best_col)]};
  double force{0.0};
  for (int pass{0}; pass < 2; ++pass) {
    Vec3 moment{Vec3::Zero()};
    double weight{0.0};
    force = 0.0;
    int active{0};
    for (std::size_t k{0}; k < hand_description::kTaxels; ++k) {
      const double code{static_cast<double>(image[k])};
      if (code <= config_.threshold_counts) continue;
      const Vec3& p{layout_.positions_t_m[k]};
      if (p.dot(centre) < cos_window_ * r * r) continue;
      const double w{(code - config_.threshold_counts) * layout_.areas_m2[k]};
      moment += w * p;
      weight += w;
      force += code * layout_.areas_m2[k];
      ++active;
    }
    if (active < config_.min_taxels || !(weight > 0.0)) return out;
    out.active_taxels = active;
    centre = r * (moment / weight).normalized();
  }
  if (config_.paraboloid_refinement && out.active_taxels >= 6) {
    // Tangent basis at the centroid, and azimuthal-equidistant coordinates of each taxel about it.
    const Vec3 n{centre / r};
    const Vec3 e1{(std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized()};
    const Vec3 e2{n.cross(e1)};
    Eigen::Matrix4d ata{Eigen::Matrix4d::Zero()};
    Eigen::Vector4d atb{Eigen::Vector4d::Zero()};
    for (std::size_t k{0}; k < hand_description::kTaxels; ++k) {
      const double code{static_cast<double>(image[k])};
      if (code <= config_.threshold_counts) continue;
      const Vec3& p{layout_.positions_t_m[k]};
      if (p.dot(centre) < cos_window_ * r * r) continue;
      const Vec3 u{p / r};
      const double angle{std::acos(std::clamp(u.dot(n), -1.0, 1.0))};
      const Vec3 tangent{u - u.dot(n) * n};
      const double tn{tangent.norm()};
      const double x{tn > 0.0 ? r * angle * tangent.dot(e1) / tn : 0.0};
      const double y{tn > 0.0 ? r * angle * tangent.dot(e2) / tn : 0.0};
      const Eigen::Vector4d row{1.0, x, y, x * x + y * y};
      ata += row * row.transpose();
      atb += row * (code * code);
    }
    const Eigen::Vector4d c{ata.ldlt().solve(atb)};
    if (c.allFinite() && c(3) < 0.0) {
      const double x0{-c(1) / (2.0 * c(3))};
      const double y0{-c(2) / (2.0 * c(3))};
      const double d{std::hypot(x0, y0)};
      // Accept shifts within the window only (a degenerate fit can throw the centre far away).
      if (d < config_.window_rad * r) {
        const Vec3 dir{d > 0.0 ? Vec3{(x0 * e1 + y0 * e2) / d} : e1};
        centre = r * (std::cos(d / r) * n + std::sin(d / r) * dir);
        out.refined = true;
      }
    }
  }
  out.in_contact = true;
  out.point_t_m = centre;
  out.alpha_f = chart_.coordinates(out.point_t_m);
  out.force_n = force * config_.pascal_per_count;
  out.at_edge = best_row == 0 || best_col == 0 || best_row + 1 == rows || best_col + 1 == cols;
  return out;
}

Vec4 contact_force_from_wrench(const Vec6& wrench_s, const Se3& g_ts, const Se3& g_t_lf) noexcept {
  // Everything in T's axes first: f and tau (about T's origin) of the object's action on the tip.
  const Vec3 f_t{g_ts.rotation * wrench_s.head<3>()};
  const Vec3 tau_t{g_ts.rotation * wrench_s.tail<3>() + g_ts.translation.cross(f_t)};
  // About the contact point, then the finger's action on the object (the negative), in L_f.
  const Vec3 tau_c{tau_t - g_t_lf.translation.cross(f_t)};
  const Mat3& r_lf{g_t_lf.rotation};
  Vec4 x;
  x.head<3>() = -(r_lf.transpose() * f_t);
  x(3) = -r_lf.col(2).dot(tau_c);
  return x;
}

bool contact_point_from_wrench(const Vec6& wrench_s, const Se3& g_ts, double fingertip_radius_m, double min_force_n,
                               Vec3& point_t_m) noexcept {
  const Vec3 f{g_ts.rotation * wrench_s.head<3>()};
  const Vec3 tau{g_ts.rotation * wrench_s.tail<3>() + g_ts.translation.cross(f)};
  const double f2{f.squaredNorm()};
  if (!(f2 > min_force_n * min_force_n)) return false;
  // Line of action: p0 + s f, p0 = f x tau / |f|^2 its point nearest T's origin.
  const Vec3 p0{f.cross(tau) / f2};
  const double d2{fingertip_radius_m * fingertip_radius_m - p0.squaredNorm()};
  if (d2 < 0.0) return false;
  // The force on the tip pushes inward: it enters the sphere where s is smallest.
  const double s{-std::sqrt(d2 / f2)};
  point_t_m = p0 + s * f;
  return true;
}

}  // namespace handrig::manipulation

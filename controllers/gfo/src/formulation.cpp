#include "handrig/gfo/formulation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace handrig::gfo {

std::string_view to_string(Representation representation) {
  return representation == Representation::hhm ? "hhm" : "bhm";
}

namespace {

using Flat16 = Eigen::Matrix<double, 16, 1>;

// Writes a symmetric pair (r, c), (c, r) of a column-major n x n flat matrix.
void set_symmetric(Flat16& flat, int n, int r, int c, double value) {
  flat(r + n * c) = value;
  flat(c + n * r) = value;
}

int block_dim_of(ContactModel model, Representation representation) {
  if (representation == Representation::hhm) {
    // A Hermitian 2x2 block is held as its real 4x4 embedding.
    return model == ContactModel::point_with_friction ? 2 : 4;
  }
  return model == ContactModel::point_with_friction ? 3 : 4;
}

// dP_i/dx_j of the representation's cone matrix (eqs. 4, 5, 7, 8), flat column-major.
void fill_cone_map(ContactBlock& block, Representation representation, double mu, double mu_t) {
  block.A.setZero();
  const int n = block.block_dim;
  Flat16 col;
  auto column = [&](int) { col.setZero(); };
  auto store = [&](int j) { block.A.col(j) = col; };
  if (representation == Representation::hhm) {
    if (block.model == ContactModel::point_with_friction) {
      // P = [[mu x3 + x1, x2], [x2, mu x3 - x1]]
      column(0); col(0) = 1.0; col(3) = -1.0; store(0);
      column(1); set_symmetric(col, n, 0, 1, 1.0); store(1);
      column(2); col(0) = mu; col(3) = mu; store(2);
    } else {
      // Real embedding [[X, -Y], [Y, X]] of X + jY = eq. (8).
      column(0);
      col(0 + 4 * 0) = 1.0 / mu; col(2 + 4 * 2) = 1.0 / mu;
      col(1 + 4 * 1) = -1.0 / mu; col(3 + 4 * 3) = -1.0 / mu;
      store(0);
      column(1);
      set_symmetric(col, n, 0, 1, 1.0 / mu); set_symmetric(col, n, 2, 3, 1.0 / mu);
      store(1);
      column(2);
      for (int k = 0; k < 4; ++k) col(k + 4 * k) = 1.0;
      store(2);
      column(3);
      set_symmetric(col, n, 0, 3, 1.0 / mu_t); set_symmetric(col, n, 1, 2, -1.0 / mu_t);
      store(3);
    }
  } else {
    if (block.model == ContactModel::point_with_friction) {
      // Q = [[mu x3, 0, x1], [0, mu x3, x2], [x1, x2, mu x3]]
      column(0); set_symmetric(col, n, 0, 2, 1.0); store(0);
      column(1); set_symmetric(col, n, 1, 2, 1.0); store(1);
      column(2); for (int k = 0; k < 3; ++k) col(k + 3 * k) = mu; store(2);
    } else {
      // eq. (5): x3 on the diagonal, (x1/mu, x2/mu, x4/mu_t) in the last column and row.
      column(0); set_symmetric(col, n, 0, 3, 1.0 / mu); store(0);
      column(1); set_symmetric(col, n, 1, 3, 1.0 / mu); store(1);
      column(2); for (int k = 0; k < 4; ++k) col(k + 4 * k) = 1.0; store(2);
      column(3); set_symmetric(col, n, 2, 3, 1.0 / mu_t); store(3);
    }
  }
}

// The structure constraints of a BHM block: an orthonormal basis of the symmetric matrices
// orthogonal to every dP/dx_j. Their span does not depend on mu, so it is computed once.
void fill_structure_basis(ContactBlock& block) {
  const int n = block.block_dim;
  const int l = block.force_dim;
  Eigen::Matrix<double, 16, Eigen::Dynamic> kept(16, 16);
  int kept_count = 0;
  auto orthogonalize = [&](Flat16 v) {
    for (int k = 0; k < kept_count; ++k) v -= kept.col(k).dot(v) * kept.col(k);
    return v;
  };
  for (int j = 0; j < l; ++j) {
    const Flat16 v = orthogonalize(block.A.col(j));
    kept.col(kept_count++) = v.normalized();
  }
  block.structure_count = 0;
  for (int c = 0; c < n; ++c) {
    for (int r = 0; r <= c; ++r) {
      Flat16 e = Flat16::Zero();
      set_symmetric(e, n, r, c, r == c ? 1.0 : std::sqrt(0.5));
      const Flat16 v = orthogonalize(e);
      if (v.norm() > 1e-6) {
        kept.col(kept_count++) = v.normalized();
        block.structure.col(block.structure_count++) = v.normalized();
      }
    }
  }
}

// det H = h00 h11 - |h01|^2 of an HHM block as the quadratic form x^T J x: h00, h11, Re h01 and
// (embedded blocks) Im h01 = entry (2, 1) of [[Re, -Im], [Im, Re]] are rows of A.
void fill_determinant_form(ContactBlock& block) {
  const int n = block.block_dim;
  const int l = block.force_dim;
  Eigen::Matrix4d form = Eigen::Matrix4d::Zero();
  for (int r = 0; r < l; ++r) {
    for (int c = 0; c < l; ++c) {
      const auto& A = block.A;
      double value = 0.5 * (A(0, r) * A(1 + n, c) + A(1 + n, r) * A(0, c)) - A(n, r) * A(n, c);
      if (n == 4) value -= A(2 + n, r) * A(2 + n, c);
      form(r, c) = value;
    }
  }
  block.determinant_form = form;
  // J is invertible (the cone has interior); identity in the unused corner keeps the fixed 4x4
  // inverse exact for l = 3.
  form.bottomRightCorner(4 - l, 4 - l).setIdentity();
  block.determinant_form_inverse = form.inverse();
  block.determinant_form_inverse.bottomRightCorner(4 - l, 4 - l).setZero();
}

}  // namespace

Formulation::Formulation(std::span<const ContactModel> models, Representation representation)
    : representation_(representation) {
  if (models.empty()) throw std::invalid_argument("gfo::Formulation: a grasp needs at least one contact");
  if (models.size() > static_cast<std::size_t>(kMaxContacts)) {
    throw std::invalid_argument("gfo::Formulation: " + std::to_string(models.size()) +
                                " contacts, more than the limit of " + std::to_string(kMaxContacts) +
                                " (kMaxContacts)");
  }
  blocks_.resize(models.size());
  for (std::size_t i = 0; i < models.size(); ++i) {
    ContactBlock& block = blocks_[i];
    block.model = models[i];
    block.force_dim = force_components(models[i]);
    block.block_dim = block_dim_of(models[i], representation);
    block.weight = (representation == Representation::hhm &&
                    models[i] == ContactModel::soft_finger)
                       ? 0.5
                       : 1.0;
    block.hermitian_2x2 = representation == Representation::hhm;
    block.x_offset = force_dim_;
    block.flat_offset = flat_dim_;
    block.eig_offset = eigen_count_;
    force_dim_ += block.force_dim;
    flat_dim_ += block.block_dim * block.block_dim;
    eigen_count_ += block.block_dim;
    weighted_dim_ += block.weight * block.block_dim;
    if (representation == Representation::bhm) {
      fill_cone_map(block, representation, 1.0, 1.0);
      fill_structure_basis(block);
    }
  }
  grasp_map_ = Eigen::MatrixXd::Zero(6, force_dim_);
  wrench_rows_ = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, force_dim_);
  scratch_rows_ = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, force_dim_);
}

InputCheck Formulation::update(std::span<const Contact> contacts, const Wrench& wrench) {
  // Validate everything before touching the stored problem, so a bad cycle leaves it intact.
  if (contacts.size() != blocks_.size()) return {InputError::wrong_contact_count, -1};
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    if (contacts[i].model != blocks_[i].model) {
      return {InputError::model_changed, static_cast<int>(i)};
    }
    const InputError error = check_contact(contacts[i]);
    if (error != InputError::none) return {error, static_cast<int>(i)};
  }
  if (!wrench.allFinite()) return {InputError::non_finite_wrench, -1};
  if (wrench.cwiseAbs().maxCoeff() > kMaxWrenchMagnitude) return {InputError::wrench_out_of_range, -1};

  wrench_ = wrench;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Contact& contact = contacts[i];
    ContactBlock& block = blocks_[i];
    block.frame = contact_frame(contact);
    block.position_m = contact.position_m;
    block.cost_weight = contact.cost_weight;
    fill_cone_map(block, representation_, contact.mu, contact.mu_torsion_m);
    const int l = block.force_dim;
    const int n = block.block_dim;
    const auto A = block.A.topLeftCorner(n * n, l);
    // Identity in the unused corner keeps the fixed 4x4 inverse (closed form) exact for l = 3.
    Eigen::Matrix4d metric = Eigen::Matrix4d::Identity();
    metric.topLeftCorner(l, l).noalias() = block.weight * A.transpose() * A;
    block.metric_inverse = metric.inverse();
    if (block.hermitian_2x2) fill_determinant_form(block);
    block.linear_cost.setZero();
    for (int j = 0; j < l; ++j) {
      double trace = 0.0;
      for (int k = 0; k < n; ++k) trace += block.A(k + n * k, j);
      block.linear_cost(j) = block.weight * block.cost_weight * trace;
    }
    const Eigen::Vector3d& p = contact.position_m;
    auto g = grasp_map_.middleCols(block.x_offset, l);
    g.setZero();
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d f = block.frame.col(j);
      g.block<3, 1>(0, j) = f;
      g.block<3, 1>(3, j) = p.cross(f);
    }
    if (block.model == ContactModel::soft_finger) g.block<3, 1>(3, 3) = block.frame.col(2);
  }

  // Modified Gram-Schmidt of the rows of G in the inner product <a, b> = a^T M^-1 b, which is
  // the trace inner product of the B_i these rows stand for (see ContactBlock::wrench_basis).
  auto metric_dot = [&](const auto& a, const auto& b) {
    double sum = 0.0;
    for (const ContactBlock& block : blocks_) {
      const int l = block.force_dim;
      sum += a.segment(block.x_offset, l).dot(
          block.metric_inverse.topLeftCorner(l, l) * b.segment(block.x_offset, l));
    }
    return sum;
  };
  const double wrench_scale = 1.0 + wrench.lpNorm<Eigen::Infinity>();
  wrench_rank_ = 0;
  wrench_in_range_ = true;
  wrench_range_residual_ = 0.0;
  range_certificate_.setZero();
  wrench_transform_.setZero();
  scratch_rows_ = grasp_map_;  // same size: no allocation; orthogonalized in place
  for (int i = 0; i < 6; ++i) {
    auto row = scratch_rows_.row(i);
    Eigen::Matrix<double, 1, 6> transform = Eigen::Matrix<double, 1, 6>::Unit(i);
    double rhs = wrench(i);
    const double original_norm = std::sqrt(metric_dot(row.transpose(), row.transpose()));
    for (int q = 0; q < wrench_rank_; ++q) {
      const double c = metric_dot(wrench_rows_.row(q).transpose(), row.transpose());
      row -= c * wrench_rows_.row(q);
      transform -= c * wrench_transform_.row(q);
      rhs -= c * wrench_rhs_(q);
    }
    const double norm = std::sqrt(metric_dot(row.transpose(), row.transpose()));
    if (norm <= 1e-9 * original_norm || original_norm == 0.0) {
      // This constraint is a combination of the earlier ones: the wrench must agree with them.
      if (std::abs(rhs) > 1e-9 * wrench_scale) {
        // transform * G ~ 0 while transform * w != 0: transform is a wrench-space functional
        // that no contact force can change but the requested wrench does.
        if (std::abs(rhs) > wrench_range_residual_) {
          range_certificate_ = (rhs > 0.0 ? 1.0 : -1.0) * transform.transpose().normalized();
        }
        wrench_in_range_ = false;
        wrench_range_residual_ = std::max(wrench_range_residual_, std::abs(rhs));
      }
      continue;
    }
    wrench_rows_.row(wrench_rank_) = row / norm;
    wrench_transform_.row(wrench_rank_) = transform / norm;
    wrench_rhs_(wrench_rank_) = rhs / norm;
    ++wrench_rank_;
  }
  for (int q = wrench_rank_; q < 6; ++q) {
    wrench_rows_.row(q).setZero();
    wrench_transform_.row(q).setZero();
    wrench_rhs_(q) = 0.0;
  }
  for (ContactBlock& block : blocks_) {
    const int l = block.force_dim;
    const int n = block.block_dim;
    block.wrench_basis.setZero();
    for (int q = 0; q < wrench_rank_; ++q) {
      const Eigen::Vector4d beta =
          block.metric_inverse * [&] {
            Eigen::Vector4d v = Eigen::Vector4d::Zero();
            v.head(l) = wrench_rows_.row(q).segment(block.x_offset, l).transpose();
            return v;
          }();
      block.wrench_basis.col(q).head(n * n).noalias() =
          block.A.topLeftCorner(n * n, l) * beta.head(l);
    }
  }
  return {};
}

void Formulation::matrix_of_forces(const Eigen::Ref<const Eigen::VectorXd>& x,
                                   Eigen::Ref<Eigen::VectorXd> flat) const {
  for (const ContactBlock& block : blocks_) {
    const int n2 = block.block_dim * block.block_dim;
    flat.segment(block.flat_offset, n2).noalias() =
        block.A.topLeftCorner(n2, block.force_dim) * x.segment(block.x_offset, block.force_dim);
  }
}

void Formulation::forces_of_matrix(const Eigen::Ref<const Eigen::VectorXd>& flat,
                                   Eigen::Ref<Eigen::VectorXd> x) const {
  for (const ContactBlock& block : blocks_) {
    const int n2 = block.block_dim * block.block_dim;
    const int l = block.force_dim;
    x.segment(block.x_offset, l).noalias() =
        block.metric_inverse.topLeftCorner(l, l) *
        (block.weight * block.A.topLeftCorner(n2, l).transpose() *
         flat.segment(block.flat_offset, n2));
  }
}

double Formulation::trace_inner(const Eigen::Ref<const Eigen::VectorXd>& a,
                                const Eigen::Ref<const Eigen::VectorXd>& b) const {
  double sum = 0.0;
  for (const ContactBlock& block : blocks_) {
    const int n2 = block.block_dim * block.block_dim;
    sum += block.weight * a.segment(block.flat_offset, n2).dot(b.segment(block.flat_offset, n2));
  }
  return sum;
}

Formulation::~Formulation() = default;
Formulation::Formulation(const Formulation& other) = default;
Formulation::Formulation(Formulation&& other) noexcept = default;
Formulation& Formulation::operator=(const Formulation& other) = default;
Formulation& Formulation::operator=(Formulation&& other) noexcept = default;

int Formulation::constraint_count() const {
  int count = wrench_rank_;
  for (const ContactBlock& block : blocks_) count += block.structure_count;
  return count;
}

void Formulation::constraint_matrices(Eigen::Ref<Eigen::MatrixXd> matrices, Eigen::Ref<Eigen::VectorXd> rhs) const {
  if (matrices.rows() != flat_dim_ || matrices.cols() != constraint_count() || rhs.size() != constraint_count())
    throw std::invalid_argument{"Formulation::constraint_matrices: size the outputs flat_dim() x constraint_count()"};
  matrices.setZero();
  rhs.setZero();
  for (int q = 0; q < wrench_rank_; ++q) rhs(q) = wrench_rhs_(q);
  int column = wrench_rank_;
  for (const ContactBlock& block : blocks_) {
    const int n2 = block.block_dim * block.block_dim;
    for (int q = 0; q < wrench_rank_; ++q) {
      matrices.col(q).segment(block.flat_offset, n2) = block.wrench_basis.col(q).head(n2);
    }
    for (int s = 0; s < block.structure_count; ++s) {
      matrices.col(column++).segment(block.flat_offset, n2) = block.structure.col(s).head(n2);
    }
  }
}

void Formulation::cost_matrix(Eigen::Ref<Eigen::VectorXd> flat) const {
  flat.setZero();
  for (const ContactBlock& block : blocks_) {
    const int n = block.block_dim;
    for (int k = 0; k < n; ++k) flat(block.flat_offset + k + n * k) = block.cost_weight;
  }
}

double Formulation::objective_of_matrix(const Eigen::Ref<const Eigen::VectorXd>& flat) const {
  double phi = 0.0;
  for (const ContactBlock& block : blocks_) {
    const int n = block.block_dim;
    const Eigen::MatrixXd P =
        Eigen::Map<const Eigen::MatrixXd>(flat.data() + block.flat_offset, n, n);
    const Eigen::LLT<Eigen::MatrixXd> llt(P);
    if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
    double log_det = 0.0;
    for (int k = 0; k < n; ++k) log_det += 2.0 * std::log(llt.matrixL()(k, k));
    phi += block.weight * (block.cost_weight * P.trace() - log_det);
  }
  return phi;
}

}  // namespace handrig::gfo

#pragma once
// The grasping-force optimization problem of the paper (Problem 1, eqs. 10-14) for one grasp:
//   min Phi(P) = Tr(C P) + log det P^-1   s.t.  Tr(B_i P) = f_i,  P = P(x) > 0,
// with P(x) = sum_j A_j x_j block diagonal, one block per contact, in one of two friction-cone
// representations. The description (which contacts, which models, which representation) is fixed
// at construction, which sizes everything; update() refills the numbers each cycle without
// allocating.

#include "handrig/gfo/grasp.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace handrig::gfo {

/// How the friction cones are written as positive-definite matrices.
enum class Representation : std::uint8_t {
  /// Helmke-Hueper-Moore: 2x2 real (pcwf, eq. 7) or 2x2 Hermitian (soft, eq. 8) blocks.
  hhm,
  /// Buss-Hashimoto-Moore: 3x3 (pcwf, eq. 4) or 4x4 (soft, eq. 5) blocks with structure
  /// constraints (fixed zeros and equal diagonals) that join the wrench constraints.
  bhm,
};

std::string_view to_string(Representation representation);

/// Per-contact numbers of a formulation. Matrices are stored flat (column-major n x n) in the
/// fixed-capacity members; only the leading part given by n and l is meaningful.
struct ContactBlock {
  ContactModel model{ContactModel::point_with_friction};
  int force_dim{3};     ///< l: force components of this contact
  int block_dim{2};     ///< n_b: size of this contact's (real) matrix block
  int x_offset{0};      ///< first index of this contact's components in x
  int flat_offset{0};   ///< first index of this block in a flat block-diagonal matrix
  int eig_offset{0};    ///< first index of this block's eigenvalues in an eigenvalue list
  /// Weight of the block in traces and log det: 1, or 1/2 for a Hermitian 2x2 block held as its
  /// real 4x4 embedding [[Re, -Im], [Im, Re]] (which doubles every trace and eigenvalue).
  double weight{1.0};
  double cost_weight{1.0};            ///< C_i = cost_weight * I
  Eigen::Matrix3d frame{Eigen::Matrix3d::Identity()};  ///< [t1 t2 n], object frame
  Eigen::Vector3d position_m{Eigen::Vector3d::Zero()};
  /// Column j: dP_i/dx_j flattened (n_b*n_b entries).
  Eigen::Matrix<double, 16, 4> A{Eigen::Matrix<double, 16, 4>::Zero()};
  /// (w A^T A)^-1: the Euclidean metric of the matrix space pulled back to x_i, inverted.
  Eigen::Matrix4d metric_inverse{Eigen::Matrix4d::Identity()};
  /// c_j = w Tr(C A_j): the linear term of the objective in x (paper eq. 15).
  Eigen::Vector4d linear_cost{Eigen::Vector4d::Zero()};
  /// Orthonormal basis of the structure constraints of this block (BHM only; flat columns).
  Eigen::Matrix<double, 16, 6> structure{Eigen::Matrix<double, 16, 6>::Zero()};
  int structure_count{0};
  /// Column i: this block of the orthonormalized wrench-constraint matrix B_i (flat).
  Eigen::Matrix<double, 16, 6> wrench_basis{Eigen::Matrix<double, 16, 6>::Zero()};
  /// HHM: the block is one 2x2 real or Hermitian matrix H(x_i) (held as its real 4x4 embedding
  /// when Hermitian), whose determinant is a quadratic form of the forces, det H = x_i^T J x_i.
  /// Its log det, inverse and Hessian then have closed forms in J (the Lorentz cone's barrier).
  bool hermitian_2x2{false};
  /// J (leading l x l; HHM only), and its inverse.
  Eigen::Matrix4d determinant_form{Eigen::Matrix4d::Zero()};
  Eigen::Matrix4d determinant_form_inverse{Eigen::Matrix4d::Zero()};
};

class Formulation {
 public:
  /// Sizes a formulation for contacts of the given models. Throws std::invalid_argument if
  /// `models` is empty.
  Formulation(std::span<const ContactModel> models, Representation representation);
  // Defined in the library, so that a user's build (other flags, hence another Eigen heap
  // alignment) never frees or copies the buffers the library allocated (docs/gfo.md, "Using the
  // optimizer in another project").
  ~Formulation();
  Formulation(const Formulation& other);
  Formulation(Formulation&& other) noexcept;
  Formulation& operator=(const Formulation& other);
  Formulation& operator=(Formulation&& other) noexcept;

  /// Refills the problem for new contact geometry and wrench (object frame, SI). Allocates
  /// nothing. On bad input returns the error and leaves the previous problem intact.
  InputCheck update(std::span<const Contact> contacts, const Wrench& wrench);

  Representation representation() const { return representation_; }
  int contact_count() const { return static_cast<int>(blocks_.size()); }
  /// kl: the number of force components of all contacts.
  int force_dim() const { return force_dim_; }
  /// Size of a flat block-diagonal matrix (sum of n_b^2).
  int flat_dim() const { return flat_dim_; }
  /// Sum of the block sizes n_b (number of eigenvalues of a block-diagonal matrix).
  int eigen_count() const { return eigen_count_; }
  /// sum_b w_b n_b: the (weighted) dimension n of P; Tr(P P^-1) = weighted_dim().
  double weighted_dim() const { return weighted_dim_; }
  const std::vector<ContactBlock>& blocks() const { return blocks_; }

  /// The grasp map G (6 x kl): G x is the wrench the contact forces x exert (eq. 1).
  const Eigen::MatrixXd& grasp_map() const { return grasp_map_; }
  const Wrench& wrench() const { return wrench_; }
  /// Number of independent wrench constraints (6 unless the grasp map is rank deficient).
  int wrench_rank() const { return wrench_rank_; }
  /// Rows 0..rank-1: the wrench constraints orthonormalized (Gram-Schmidt) in the trace inner
  /// product of the B_i, as functionals of x; f_o transformed to match is wrench_rhs().
  const Eigen::Matrix<double, 6, Eigen::Dynamic>& wrench_rows() const { return wrench_rows_; }
  const Eigen::Matrix<double, 6, 1>& wrench_rhs() const { return wrench_rhs_; }
  /// The transformation T (rank x 6) with wrench_rows = T G and wrench_rhs = T w.
  const Eigen::Matrix<double, 6, 6>& wrench_transform() const { return wrench_transform_; }
  /// False when w is not in the range of G: no contact forces at all can exert it.
  bool wrench_in_range() const { return wrench_in_range_; }
  /// Size of the component of w that lies outside the range of G (0 when in range) [N or N m].
  double wrench_range_residual() const { return wrench_range_residual_; }
  /// When !wrench_in_range(): a unit y (6) with y^T G = 0 and y.w > 0.
  const Wrench& range_certificate() const { return range_certificate_; }

  // Matrix-space views, for analysis and tests (not used in the cyclic path).
  /// P(x) as a flat block-diagonal matrix.
  void matrix_of_forces(const Eigen::Ref<const Eigen::VectorXd>& x,
                        Eigen::Ref<Eigen::VectorXd> flat) const;
  /// x from a matrix in the span of the A_j (least squares per block).
  void forces_of_matrix(const Eigen::Ref<const Eigen::VectorXd>& flat,
                        Eigen::Ref<Eigen::VectorXd> x) const;
  /// Weighted trace inner product <X, Y> = sum_b w_b Tr(X_b Y_b) of flat block matrices.
  double trace_inner(const Eigen::Ref<const Eigen::VectorXd>& a,
                     const Eigen::Ref<const Eigen::VectorXd>& b) const;
  /// How many constraint matrices constraint_matrices() gives: wrench_rank() + the structure
  /// constraints.
  int constraint_count() const;
  /// The flat B_i (i < wrench_rank()) and the structure constraints: all constraint matrices,
  /// orthonormal in trace_inner, as the columns of `matrices` (flat_dim() x constraint_count(),
  /// sized by the caller); their right-hand sides in `rhs` (constraint_count()).
  void constraint_matrices(Eigen::Ref<Eigen::MatrixXd> matrices, Eigen::Ref<Eigen::VectorXd> rhs) const;
  /// The weighting matrix C, flat.
  void cost_matrix(Eigen::Ref<Eigen::VectorXd> flat) const;
  /// Phi(P) for a flat P (+infinity when P is not positive definite).
  double objective_of_matrix(const Eigen::Ref<const Eigen::VectorXd>& flat) const;

 private:
  Representation representation_{Representation::hhm};
  std::vector<ContactBlock> blocks_;
  int force_dim_{0};
  int flat_dim_{0};
  int eigen_count_{0};
  double weighted_dim_{0.0};
  Eigen::MatrixXd grasp_map_;
  Wrench wrench_{Wrench::Zero()};
  Eigen::Matrix<double, 6, Eigen::Dynamic> wrench_rows_;
  Eigen::Matrix<double, 6, 1> wrench_rhs_{Eigen::Matrix<double, 6, 1>::Zero()};
  Eigen::Matrix<double, 6, 6> wrench_transform_{Eigen::Matrix<double, 6, 6>::Zero()};
  Eigen::Matrix<double, 6, Eigen::Dynamic> scratch_rows_;
  int wrench_rank_{0};
  bool wrench_in_range_{true};
  double wrench_range_residual_{0.0};
  Wrench range_certificate_{Wrench::Zero()};
};

}  // namespace handrig::gfo

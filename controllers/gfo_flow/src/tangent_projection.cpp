#include "handrig/gfo_flow/continuous_flow.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cmath>

namespace handrig::gfo_flow {

void project_onto_tangent(const gfo::Formulation& formulation,
                          const Eigen::Ref<const Eigen::VectorXd>& x_flat,
                          Eigen::Ref<Eigen::VectorXd> projected_flat) {
  // First onto the span of the A_j (per block least squares in the same inner product), so that a
  // symmetric 4x4 block that is not the embedding of a Hermitian 2x2 loses its foreign part.
  Eigen::VectorXd coefficients{Eigen::VectorXd::Zero(formulation.force_dim())};
  formulation.forces_of_matrix(x_flat, coefficients);
  Eigen::VectorXd in_span{Eigen::VectorXd::Zero(formulation.flat_dim())};
  formulation.matrix_of_forces(coefficients, in_span);
  // Then remove the components along the constraint matrices, which are orthonormal in
  // trace_inner (structure constraints are orthogonal to the span already and drop out).
  Eigen::MatrixXd constraints(formulation.flat_dim(), formulation.constraint_count());
  Eigen::VectorXd rhs(formulation.constraint_count());
  formulation.constraint_matrices(constraints, rhs);
  for (Eigen::Index k = 0; k < constraints.cols(); ++k) {
    in_span -= formulation.trace_inner(constraints.col(k), in_span) * constraints.col(k);
  }
  projected_flat = in_span;
}

bool h_of(const gfo::Formulation& formulation, const Eigen::Ref<const Eigen::VectorXd>& p_flat,
          Eigen::Ref<Eigen::VectorXd> h_flat) {
  Eigen::VectorXd inverse{Eigen::VectorXd::Zero(formulation.flat_dim())};
  for (const gfo::ContactBlock& block : formulation.blocks()) {
    const Eigen::Index n = block.block_dim;
    const Eigen::MatrixXd p =
        Eigen::Map<const Eigen::MatrixXd>(p_flat.data() + block.flat_offset, n, n);
    // One block at a time: P is block diagonal, and a Cholesky factor doubles as the test of
    // positive definiteness (P^-1 of an indefinite P is not on the flow's domain).
    const Eigen::LLT<Eigen::MatrixXd> llt{p};
    if (llt.info() != Eigen::Success) return false;
    Eigen::Map<Eigen::MatrixXd>(inverse.data() + block.flat_offset, n, n) =
        llt.solve(Eigen::MatrixXd::Identity(n, n));
  }
  project_onto_tangent(formulation, inverse, h_flat);
  return true;
}

void projected_cost(const gfo::Formulation& formulation, Eigen::Ref<Eigen::VectorXd> pi_c_flat) {
  Eigen::VectorXd c{Eigen::VectorXd::Zero(formulation.flat_dim())};
  formulation.cost_matrix(c);
  project_onto_tangent(formulation, c, pi_c_flat);
}

double trace_norm(const gfo::Formulation& formulation,
                  const Eigen::Ref<const Eigen::VectorXd>& x_flat) {
  return std::sqrt(formulation.trace_inner(x_flat, x_flat));
}

}  // namespace handrig::gfo_flow

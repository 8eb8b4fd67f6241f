// Eigen-decomposition of a small symmetric matrix by cyclic Jacobi rotations (Golub & Van Loan,
// Matrix Computations, 8.5), for the alignment check's 6 x 6 information matrix.
//
// Why not Eigen::SelfAdjointEigenSolver: for a fixed 6 x 6 matrix it instantiates Householder
// tridiagonalisation over dynamic blocks and the general matrix-product kernels, several seconds
// of compile time in every translation unit that builds a pipeline (bench/RESULTS.md, 'Issue 16:
// compile time of a translation unit'); these lines cost a fraction of that. On a positive
// semi-definite matrix Jacobi is also the more accurate method for the small eigenvalues
// (Demmel & Veselic 1992), which are the ones the check reads.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace sage_icp::detail {

template <int N>
struct SymmetricEigen {
    Eigen::Matrix<double, N, 1> values;   ///< ascending
    Eigen::Matrix<double, N, N> vectors;  ///< orthonormal columns, in the order of `values`
};

/// Eigenvalues and eigenvectors of the symmetric matrix `a` (only its upper triangle is read).
template <int N>
SymmetricEigen<N> symmetricEigen(const Eigen::Matrix<double, N, N> &a) {
    Eigen::Matrix<double, N, N> A = a.template selfadjointView<Eigen::Upper>();
    Eigen::Matrix<double, N, N> V = Eigen::Matrix<double, N, N>::Identity();
    const double tolerance = 1e-32 * A.squaredNorm();  // (1e-16 relative to ||A||_F)^2
    for (int sweep = 0; sweep < 32; ++sweep) {
        double off = 0.0;
        for (int p = 0; p < N; ++p)
            for (int q = p + 1; q < N; ++q) off += A(p, q) * A(p, q);
        if (!(off > tolerance)) break;  // converged, or NaN in the input
        for (int p = 0; p < N; ++p) {
            for (int q = p + 1; q < N; ++q) {
                if (A(p, q) == 0.0) continue;
                // The rotation that zeroes A(p, q): t = tan(phi), cot(2 phi) = theta.
                const double theta = (A(q, q) - A(p, p)) / (2.0 * A(p, q));
                const double t = std::abs(theta) > 1e150
                                     ? 0.5 / theta
                                     : std::copysign(1.0, theta) /
                                           (std::abs(theta) + std::sqrt(theta * theta + 1.0));
                const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < N; ++k) {  // A <- A J
                    const double kp = A(k, p), kq = A(k, q);
                    A(k, p) = c * kp - s * kq;
                    A(k, q) = s * kp + c * kq;
                }
                for (int k = 0; k < N; ++k) {  // A <- J^T A
                    const double pk = A(p, k), qk = A(q, k);
                    A(p, k) = c * pk - s * qk;
                    A(q, k) = s * pk + c * qk;
                }
                A(p, q) = A(q, p) = 0.0;
                for (int k = 0; k < N; ++k) {  // V <- V J
                    const double kp = V(k, p), kq = V(k, q);
                    V(k, p) = c * kp - s * kq;
                    V(k, q) = s * kp + c * kq;
                }
            }
        }
    }
    int order[N];
    for (int i = 0; i < N; ++i) order[i] = i;
    std::stable_sort(order, order + N, [&](int i, int j) { return A(i, i) < A(j, j); });
    SymmetricEigen<N> result;
    for (int i = 0; i < N; ++i) {
        result.values(i) = A(order[i], order[i]);
        result.vectors.col(i) = V.col(order[i]);
    }
    return result;
}

}  // namespace sage_icp::detail

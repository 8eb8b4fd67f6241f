// SE(3) exponential and logarithm on Eigen types, with xi = [translation part v, rotation w] as in
// Sophus, so that the Gauss-Newton step dx of registration.hpp is applied as T <- exp(dx) * T.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace sage_icp {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The skew-symmetric matrix [w]x, so that hat(w) * p == w.cross(p).
inline Eigen::Matrix3d hat(const Eigen::Vector3d &w) {
    Eigen::Matrix3d m;
    m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
    return m;
}

namespace detail {
/// Coefficients of exp on so(3)/se(3): A = sin(t)/t, B = (1 - cos t)/t^2, C = (t - sin t)/t^3,
/// by their Taylor series below 1e-3 rad, where the closed forms lose digits to cancellation.
struct ExpCoefficients {
    double A, B, C;
    explicit ExpCoefficients(double theta2) {
        if (theta2 < 1e-6) {
            A = 1.0 - theta2 / 6.0 + theta2 * theta2 / 120.0;
            B = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
            C = 1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0;
        } else {
            const double theta = std::sqrt(theta2);
            const double s = std::sin(0.5 * theta);
            A = std::sin(theta) / theta;
            B = 2.0 * s * s / theta2;
            C = (theta - std::sin(theta)) / (theta2 * theta);
        }
    }
};
}  // namespace detail

/// Rodrigues' formula.
inline Eigen::Matrix3d so3Exp(const Eigen::Vector3d &w) {
    const detail::ExpCoefficients k(w.squaredNorm());
    const Eigen::Matrix3d W = hat(w);
    return Eigen::Matrix3d::Identity() + k.A * W + k.B * W * W;
}

/// Rotation vector of R (angle in [0, pi]); robust at pi through Eigen's quaternion path.
inline Eigen::Vector3d so3Log(const Eigen::Matrix3d &R) {
    const Eigen::AngleAxisd aa(R);
    return aa.angle() * aa.axis();
}

inline Eigen::Isometry3d se3Exp(const Vector6d &xi) {
    const Eigen::Vector3d w = xi.tail<3>();
    const detail::ExpCoefficients k(w.squaredNorm());
    const Eigen::Matrix3d W = hat(w);
    const Eigen::Matrix3d W2 = W * W;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Matrix3d::Identity() + k.A * W + k.B * W2;
    T.translation() = (Eigen::Matrix3d::Identity() + k.B * W + k.C * W2) * xi.head<3>();  // V v
    return T;
}

inline Vector6d se3Log(const Eigen::Isometry3d &T) {
    const Eigen::Vector3d w = so3Log(T.linear());
    const double theta2 = w.squaredNorm();
    // V^-1 = I - W/2 + D W^2 with D = (1 - (t/2) cot(t/2)) / t^2.
    double D;
    if (theta2 < 1e-6) {
        D = 1.0 / 12.0 + theta2 / 720.0 + theta2 * theta2 / 30240.0;
    } else {
        const double half = 0.5 * std::sqrt(theta2);
        D = (1.0 - half * std::cos(half) / std::sin(half)) / theta2;
    }
    const Eigen::Matrix3d W = hat(w);
    Vector6d xi;
    xi.head<3>() = (Eigen::Matrix3d::Identity() - 0.5 * W + D * W * W) * T.translation();
    xi.tail<3>() = w;
    return xi;
}

/// Rotation angle of T in radians, in [0, pi].
inline double rotationAngle(const Eigen::Isometry3d &T) {
    const double c = std::clamp((T.linear().trace() - 1.0) / 2.0, -1.0, 1.0);
    return std::acos(c);
}

/// Re-orthonormalise the rotation of a pose after many compositions.
inline Eigen::Isometry3d normalized(const Eigen::Isometry3d &T) {
    Eigen::Isometry3d out = T;
    out.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
    return out;
}

}  // namespace sage_icp

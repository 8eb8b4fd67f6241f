// Shared by the pipeline harnesses: the fuzz input is a labelled point cloud registered as two
// frames. Layout:
//   bytes 0-5  motion between the frames: tx, ty, tz in [-1, 1) m, yaw, pitch, roll in [-5, 5) deg
//   byte  6    flags (see below)        byte 7  reserved
//   then k = (size - 8) / 20 points: 16-byte KITTI `.bin` records (float32 x, y, z, reflectance),
//   followed by k uint32 SemanticKITTI label words. At most kMaxPoints are used (keeps each run
//   cheap); NaN, Inf and huge values arrive through the raw float bits.
// Frame 1 is the cloud, frame 2 the cloud seen from the moved sensor. Properties of every frame:
// the pose is finite and a rotation, the preprocessing counts add up to the input, the status
// agrees with them, and the adaptive threshold stays finite and positive. Any exception is a
// finding: registerFrame(pointer, n, ...) documents none for point data.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "fuzz_support.hpp"
#include "sage_icp/sage_icp.hpp"

namespace sage_icp::fuzz {

inline constexpr std::size_t kHeaderBytes = 8;
inline constexpr std::size_t kMaxPoints = 2048;

enum Flags : std::uint8_t {
    kVerticalCorrection = 1,  ///< KITTI's 0.205 deg correction
    kReflectanceAsTime = 2,   ///< deskew with the reflectance field as per-point time
    kKernelSigmaThird = 4,    ///< SAGE-ICP reference code's kernel scale
    kShortRange = 8,          ///< max_range 30 m instead of 100 m
    kMinRange = 16,           ///< min_range 3 m
    kStandstill = 32,         ///< frame 2 = frame 1 (ignores the motion bytes)
};

/// double -> float without the undefined behaviour of an out-of-range conversion.
inline float toFloat(double v) {
    constexpr double kMax = std::numeric_limits<float>::max();
    if (v > kMax) return std::numeric_limits<float>::infinity();
    if (v < -kMax) return -std::numeric_limits<float>::infinity();
    return static_cast<float>(v);  // NaN stays NaN
}

template <class Pipeline>
void checkFrame(const Pipeline &icp, const FrameResult &r, std::size_t n) {
    if (!r.pose.matrix().allFinite()) finding("the pose is not finite");
    const Eigen::Matrix3d R = r.pose.linear();
    if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6) ||
        !(std::abs(R.determinant() - 1.0) < 1e-6)) {
        finding("the pose's rotation is not orthonormal");
    }
    if (r.pose.matrix().row(3) != Eigen::RowVector4d(0, 0, 0, 1)) finding("bad homogeneous row");
    if (icp.pose().matrix() != r.pose.matrix()) finding("pose() differs from the frame's pose");
    const PreprocessStats &s = r.preprocess;
    if (s.input != n || s.non_finite + s.out_of_range + s.label_dropped + s.kept != n) {
        finding("preprocessing counts do not add up to the input");
    }
    if ((r.num_source_points == 0) != (r.status == FrameStatus::kNoValidPoints)) {
        finding("status no_valid_points disagrees with the number of source points");
    }
    if (r.num_source_points > r.num_frame_points || r.num_frame_points > s.kept) {
        finding("downsampling produced more points than it was given");
    }
    if (!(std::isfinite(icp.sigma()) && icp.sigma() > 0.0)) finding("sigma is not finite and > 0");
}

template <class Pipeline>
void runTwoFrames(const std::uint8_t *data, std::size_t size) {
    if (size < kHeaderBytes) return;
    const auto unit = [&](int i) { return (static_cast<double>(data[i]) - 128.0) / 128.0; };
    const double deg = M_PI / 180.0;
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    motion.linear() = (Eigen::AngleAxisd(5 * deg * unit(3), Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(5 * deg * unit(4), Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(5 * deg * unit(5), Eigen::Vector3d::UnitX()))
                          .toRotationMatrix();
    motion.translation() = Eigen::Vector3d(unit(0), unit(1), unit(2));
    const std::uint8_t flags = data[6];
    if (flags & kStandstill) motion.setIdentity();

    const std::size_t k = (size - kHeaderBytes) / 20;
    const std::size_t n = std::min(k, kMaxPoints);
    std::vector<io::KittiPoint> first(n), second(n);
    std::vector<std::uint32_t> labels(n);
    std::vector<double> times(n);
    if (n > 0) {  // memcpy from / to an empty vector's null data() is undefined
        std::memcpy(first.data(), data + kHeaderBytes, n * sizeof(io::KittiPoint));
        std::memcpy(labels.data(), data + kHeaderBytes + k * sizeof(io::KittiPoint),
                    n * sizeof(std::uint32_t));
    }
    const Eigen::Isometry3d inverse = motion.inverse();
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d q = inverse * Eigen::Vector3d(first[i].x, first[i].y, first[i].z);
        second[i] = {toFloat(q.x()), toFloat(q.y()), toFloat(q.z()), first[i].intensity};
        times[i] = first[i].intensity;
    }

    typename Pipeline::Config config;
    config.pipeline.num_threads = 1;
    config.pipeline.preprocess.kitti_vertical_correction = flags & kVerticalCorrection;
    config.pipeline.preprocess.max_range = (flags & kShortRange) ? 30.0 : 100.0;
    config.pipeline.preprocess.min_range = (flags & kMinRange) ? 3.0 : 0.0;
    config.pipeline.registration.kernel =
        (flags & kKernelSigmaThird) ? KernelScale::kSigmaThird : KernelScale::kSigma;
    Pipeline icp(config);
    const double *t = (flags & kReflectanceAsTime) ? times.data() : nullptr;
    checkFrame(icp, icp.registerFrame(first.data(), n, labels.data(), t), n);
    checkFrame(icp, icp.registerFrame(second.data(), n, labels.data(), t), n);
}

}  // namespace sage_icp::fuzz

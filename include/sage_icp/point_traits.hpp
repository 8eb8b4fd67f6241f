// The customisation point for user point types (as small_gicp's traits): the pipeline reads a
// position, and optionally a semantic label and a per-point time, straight from the user's points,
// so any layout works without converting the scan first.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <type_traits>

namespace sage_icp {

/// Specialise `PointTraits<MyPoint>` to use your own point type. Required:
///   static Eigen::Vector3d position(const MyPoint &);
/// Optional (declare the flag `true` and provide the accessor):
///   static constexpr bool has_label = true;  static std::uint32_t label(const MyPoint &);
///   static constexpr bool has_time = true;   static double time(const MyPoint &);
/// A label is a SemanticKITTI-style word (semantic id in the low 16 bits, instance in the high 16).
/// Times may be in any unit; the pipeline normalises them to [0, 1] per scan.
///
/// The primary template below already handles every struct with members `x, y, z` (PCL-like
/// types), picking up a member `label` and a member `time` or `t` when they exist.
template <typename PointT, typename Enable = void>
struct PointTraits;

namespace detail {
template <typename T, typename = void>
struct HasXYZ : std::false_type {};
template <typename T>
struct HasXYZ<T,
              std::void_t<decltype(std::declval<T>().x),
                          decltype(std::declval<T>().y),
                          decltype(std::declval<T>().z)>> : std::true_type {};
template <typename T, typename = void>
struct HasLabelMember : std::false_type {};
template <typename T>
struct HasLabelMember<T, std::void_t<decltype(std::declval<T>().label)>> : std::true_type {};
template <typename T, typename = void>
struct HasTimeMember : std::false_type {};
template <typename T>
struct HasTimeMember<T, std::void_t<decltype(std::declval<T>().time)>> : std::true_type {};
template <typename T, typename = void>
struct HasTMember : std::false_type {};
template <typename T>
struct HasTMember<T, std::void_t<decltype(std::declval<T>().t)>> : std::true_type {};
}  // namespace detail

/// Structs with `x, y, z` members, e.g. `struct { float x, y, z; std::uint32_t label; }`.
template <typename PointT>
struct PointTraits<PointT, std::enable_if_t<detail::HasXYZ<PointT>::value>> {
    static constexpr bool has_label = detail::HasLabelMember<PointT>::value;
    static constexpr bool has_time =
        detail::HasTimeMember<PointT>::value || detail::HasTMember<PointT>::value;

    static Eigen::Vector3d position(const PointT &p) {
        return {static_cast<double>(p.x), static_cast<double>(p.y), static_cast<double>(p.z)};
    }
    template <typename P = PointT>
    static std::uint32_t label(const P &p) {
        return static_cast<std::uint32_t>(p.label);
    }
    template <typename P = PointT>
    static double time(const P &p) {
        if constexpr (detail::HasTimeMember<P>::value) {
            return static_cast<double>(p.time);
        } else {
            return static_cast<double>(p.t);
        }
    }
};

/// Eigen vectors of any scalar: positions only.
template <typename Scalar>
struct PointTraits<Eigen::Matrix<Scalar, 3, 1>> {
    static constexpr bool has_label = false;
    static constexpr bool has_time = false;
    static Eigen::Vector3d position(const Eigen::Matrix<Scalar, 3, 1> &p) {
        return p.template cast<double>();
    }
};

/// Eigen 4-vectors (x, y, z, intensity as in KITTI `.bin` files): the fourth entry is ignored.
template <typename Scalar>
struct PointTraits<Eigen::Matrix<Scalar, 4, 1>> {
    static constexpr bool has_label = false;
    static constexpr bool has_time = false;
    static Eigen::Vector3d position(const Eigen::Matrix<Scalar, 4, 1> &p) {
        return p.template head<3>().template cast<double>();
    }
};

}  // namespace sage_icp

// The SemanticKITTI label ids (semantic-kitti.yaml) that the tests build their scenes from, in one
// place: the test files share translation units (tests/CMakeLists.txt, unity build).
#pragma once

#include "sage_icp/labelled_cloud.hpp"

namespace sage_icp::test::semantic_kitti_ids {

inline constexpr Label kCar = 10;
inline constexpr Label kRoad = 40;
inline constexpr Label kParking = 44;
inline constexpr Label kSidewalk = 48;
inline constexpr Label kBuilding = 50;
inline constexpr Label kPole = 80;

}  // namespace sage_icp::test::semantic_kitti_ids

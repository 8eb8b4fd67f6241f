// Internal: KITTI's ground truth (GPS/INS) disagrees in height by up to a few metres where a
// sequence revisits a place, so a world laid out along it could not look the same twice. This
// gives revisiting poses the height of the earlier visit.
#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace sage_icp::sim::detail {

/// Where a pose comes within 5 m of a pose driven at least 60 m earlier, sets its height to that
/// pose's (corrected) height; in between, the correction ramps to zero over 150 m of path.
void levelRevisits(std::vector<Eigen::Isometry3d> &poses);

}  // namespace sage_icp::sim::detail

// AssociationPolicy of KISS-ICP: the Euclidean nearest map point among the 27 voxels around the
// source point, kept when closer than the correspondence threshold.
//
// The AssociationPolicy concept:
//   struct Setting;
//   template <class Map>
//   bool find(const Map &, const Eigen::Vector3d &p, Label label, double max_distance,
//             Eigen::Vector3d &match) const;
// Map::forEachCandidate(p, f) calls f(const Eigen::Vector3d &q, Label) for each candidate.
#pragma once

#include <Eigen/Core>
#include <limits>

#include "sage_icp/labelled_cloud.hpp"

namespace sage_icp {

struct NearestNeighbor {
    struct Setting {};

    NearestNeighbor() = default;
    explicit NearestNeighbor(const Setting &) {}

    template <class Map>
    bool find(const Map &map,
              const Eigen::Vector3d &p,
              Label /*label*/,
              double max_distance,
              Eigen::Vector3d &match) const {
        double best = std::numeric_limits<double>::max();
        map.forEachCandidate(p, [&](const Eigen::Vector3d &q, Label) {
            const double d2 = (q - p).squaredNorm();
            if (d2 < best) {
                best = d2;
                match = q;
            }
        });
        return best < max_distance * max_distance;
    }
};

}  // namespace sage_icp

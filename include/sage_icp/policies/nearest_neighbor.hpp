// AssociationPolicy of KISS-ICP: the Euclidean nearest map point among the 27 voxels around the
// source point, kept when closer than the correspondence threshold.
//
// The AssociationPolicy concept:
//   struct Setting;
//   template <class Map>
//   bool find(const Map &, const Eigen::Vector3d &p, Label label, double max_distance,
//             Eigen::Vector3d &match) const;
// Map::forEachCandidate(p, f) calls f(const Eigen::Vector3d &q, Label) for each candidate; f may
// return the squared distance beyond which nothing can improve its choice (see voxel_store.hpp).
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
        // Only neighbours closer than the gate can be accepted, so the gate is the first bound.
        double best = max_distance * max_distance;
        bool found = false;
        map.forEachCandidate(p, [&](const Eigen::Vector3d &q, Label) {
            const double d2 = (q - p).squaredNorm();
            if (d2 < best) {
                best = d2;
                match = q;
                found = true;
            }
            return best;
        });
        return found;
    }
};

}  // namespace sage_icp

// The adaptive correspondence threshold of KISS-ICP (Vizzo et al. 2023, Sec. III-C; SAGE-ICP
// eq. 4): sigma is the RMS of the deviations between motion prediction and registration result.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

#include "sage_icp/detail/setting_check.hpp"
#include "sage_icp/se3.hpp"

namespace sage_icp {

class AdaptiveThreshold {
  public:
    struct Setting {
        double initial_threshold = 2.0;  ///< tau_0 [m], finite, > 0
        double min_motion = 0.1;  ///< delta_min [m], finite, >= 0: smaller deviations not counted

        /// Throws std::invalid_argument naming the first invalid setting.
        void validate() const {
            const detail::SettingCheck check("adaptive_threshold.hpp");
            check.positive("initial_threshold", initial_threshold);
            check.nonNegative("min_motion", min_motion);
        }
    };

    AdaptiveThreshold(const Setting &setting, double max_range)
        : max_range_(max_range),
          min_motion_(setting.min_motion),
          // As KISS-ICP 1.x, tau_0 counts as the first sample.
          sum_of_squares_(setting.initial_threshold * setting.initial_threshold) {
        setting.validate();
    }

    /// delta(dT) = |t| + 2 r_max sin(theta / 2): the largest displacement dT causes to a point
    /// within the sensor's range.
    double modelError(const Eigen::Isometry3d &deviation) const {
        const double theta = rotationAngle(deviation);
        return deviation.translation().norm() + 2.0 * max_range_ * std::sin(theta / 2.0);
    }

    /// Feed ΔT = prediction⁻¹ · estimate of the last frame.
    void update(const Eigen::Isometry3d &deviation) {
        const double delta = modelError(deviation);
        if (delta > min_motion_) {
            sum_of_squares_ += delta * delta;
            ++num_samples_;
        }
    }

    /// sigma_t; correspondences farther than 3 sigma are rejected.
    double sigma() const { return std::sqrt(sum_of_squares_ / static_cast<double>(num_samples_)); }

  private:
    double max_range_;
    double min_motion_;
    double sum_of_squares_;
    long num_samples_ = 1;
};

}  // namespace sage_icp

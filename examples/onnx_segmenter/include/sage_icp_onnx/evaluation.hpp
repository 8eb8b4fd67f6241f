// Per-class IoU of predicted class indices against SemanticKITTI ground truth, on points (the
// SemanticKITTI benchmark's measure). Ground-truth ids go through the config's learning_map; ids
// it does not list (unlabeled, classes the model does not know) are ignored, as in the benchmark.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

namespace sage_icp::onnx {

class ConfusionMatrix {
  public:
    explicit ConfusionMatrix(int num_classes)
        : n_(num_classes), counts_(static_cast<std::size_t>(num_classes * num_classes), 0) {}

    /// `predicted`: class index per point (-1: none); `truth`: SemanticKITTI label words.
    void add(const std::vector<std::int32_t> &predicted,
             const std::vector<std::uint32_t> &truth,
             const std::map<std::uint32_t, int> &learning_map) {
        for (std::size_t i = 0; i < predicted.size() && i < truth.size(); ++i) {
            const auto it = learning_map.find(truth[i] & 0xFFFFu);
            if (it == learning_map.end()) continue;
            const int p = predicted[i];
            if (p < 0 || p >= n_) {
                ++missed_;
                continue;
            }
            ++counts_[static_cast<std::size_t>(it->second * n_ + p)];
        }
    }

    /// Points of class k in the ground truth (evaluated points only).
    std::uint64_t support(int k) const {
        std::uint64_t s = 0;
        for (int p = 0; p < n_; ++p) s += at(k, p);
        return s;
    }
    /// IoU of class k; negative when the class is absent from both truth and prediction.
    double iou(int k) const {
        std::uint64_t fp = 0;
        for (int t = 0; t < n_; ++t) fp += t == k ? 0 : at(t, k);
        const std::uint64_t tp = at(k, k), uni = support(k) + fp;
        return uni == 0 ? -1.0 : double(tp) / double(uni);
    }
    /// Mean over the classes present in the ground truth.
    double meanIoU() const {
        double sum = 0.0;
        int count = 0;
        for (int k = 0; k < n_; ++k) {
            if (support(k) == 0) continue;
            sum += iou(k);
            ++count;
        }
        return count ? sum / count : 0.0;
    }
    /// Evaluated points that received no class (should stay 0: every point gets a label).
    std::uint64_t missed() const { return missed_; }

  private:
    std::uint64_t at(int truth, int pred) const {
        return counts_[static_cast<std::size_t>(truth * n_ + pred)];
    }
    int n_;
    std::vector<std::uint64_t> counts_;
    std::uint64_t missed_ = 0;
};

}  // namespace sage_icp::onnx

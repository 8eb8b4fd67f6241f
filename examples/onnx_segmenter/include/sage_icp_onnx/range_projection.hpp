// Spherical projection of a scan to a range image and back (RangeNet++, Milioto et al., IROS
// 2019, Sec. III-A and III-C), independent of any ML runtime.
//
// Pixel (v, u) of an H x W image: u = floor(0.5 (1 - yaw / pi) W), v = floor((1 - (pitch -
// fov_down) / fov) H), clamped to the image. When several points fall in one pixel the nearest
// owns it (smallest index on ties), as RangeNet++ keeps the closest return. train.py's project()
// is the same function; keep them identical.
//
// Back-projection gives every point a class, including the points that lost their pixel to a
// nearer one: they vote among the k pixels of a window around their own pixel whose range is
// nearest to theirs (RangeNet++'s GPU kNN, done here on the CPU over the window).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <vector>

#include "sage_icp/segmenter.hpp"

namespace sage_icp::onnx {

/// How the loops below run: `for_range(n, body)` must call body(begin, end) on disjoint ranges
/// covering [0, n), in any order and on any threads. Every element is independent of the others,
/// so the results do not depend on the split. The default runs body(0, n); OnnxSegmenter passes
/// OpenCV's parallel_for_, so that these loops share the network's thread pool (an OpenMP pool
/// beside OpenCV's spins on the same two cores: bench/RESULTS.md, issue 19).
using RangeBody = std::function<void(std::size_t begin, std::size_t end)>;
using ForRange = std::function<void(std::size_t n, const RangeBody &body)>;

inline void serialForRange(std::size_t n, const RangeBody &body) {
    if (n > 0) body(0, n);
}

struct ProjectionSetting {
    int height = 64;
    int width = 2048;
    double fov_up_deg = 3.0;
    double fov_down_deg = -25.0;
};

struct BackProjectionSetting {
    int window = 5;       ///< odd side of the square search window [pixels]
    int k = 5;            ///< neighbours that vote
    double cutoff = 1.0;  ///< [m] neighbours farther in range than this do not vote
};

/// Channel order of RangeProjection::channels and of the network input.
enum Channel : int { kRange = 0, kX, kY, kZ, kRemission, kNumChannels };

struct RangeProjection {
    int height = 0, width = 0;
    std::vector<std::int32_t> owner;  ///< per pixel v * W + u: the owning point, -1 if empty
    std::vector<float> channels;      ///< kNumChannels x H x W raw values, 0 where empty
    std::vector<std::int32_t> pixel;  ///< per point: its pixel, -1 for points with no range
    std::vector<float> range;         ///< per point [m]
};

/// Projects n points; `out` keeps its buffers between calls. The trigonometry per point and the
/// channels per pixel run through `for_range`; which point owns a pixel is decided in one serial
/// pass in point order.
inline void project(const SegmenterPoint *points,
                    std::size_t n,
                    const ProjectionSetting &s,
                    RangeProjection &out,
                    const ForRange &for_range = serialForRange) {
    const int H = s.height, W = s.width;
    if (H <= 0 || W <= 0) throw std::invalid_argument("range projection: image size must be > 0");
    const double pi = 3.14159265358979323846;
    const double up = s.fov_up_deg * pi / 180.0, down = s.fov_down_deg * pi / 180.0;
    const double fov = up - down;
    if (!(fov > 0.0)) throw std::invalid_argument("range projection: need fov_up > fov_down");
    out.height = H;
    out.width = W;
    const std::size_t plane = static_cast<std::size_t>(H) * W;
    out.owner.assign(plane, -1);
    out.channels.resize(static_cast<std::size_t>(kNumChannels) * plane);
    out.pixel.resize(n);
    out.range.resize(n);
    for_range(n, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            const SegmenterPoint &p = points[i];
            const double x = p.x, y = p.y, z = p.z;
            const double r = std::sqrt(x * x + y * y + z * z);
            out.pixel[i] = -1;
            out.range[i] = 0.0f;
            if (!std::isfinite(r) || !(r > 1e-3)) continue;
            const double pitch = std::asin(std::clamp(z / r, -1.0, 1.0));
            const double yaw = std::atan2(y, x);
            const double uf = std::floor(0.5 * (1.0 - yaw / pi) * W);
            const double vf = std::floor((1.0 - (pitch - down) / fov) * H);
            const int u = static_cast<int>(std::clamp(uf, 0.0, double(W - 1)));
            const int v = static_cast<int>(std::clamp(vf, 0.0, double(H - 1)));
            out.pixel[i] = v * W + u;
            out.range[i] = static_cast<float>(r);
        }
    });
    for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t pix = out.pixel[i];
        if (pix < 0) continue;
        std::int32_t &o = out.owner[static_cast<std::size_t>(pix)];
        // Nearest wins; on equal ranges the earlier point keeps the pixel (as train.py).
        if (o < 0 || out.range[i] < out.range[static_cast<std::size_t>(o)]) {
            o = static_cast<std::int32_t>(i);
        }
    }
    for_range(plane, [&](std::size_t begin, std::size_t end) {
        for (std::size_t pix = begin; pix < end; ++pix) {
            const std::int32_t o = out.owner[pix];
            float *c = out.channels.data() + pix;
            if (o < 0) {
                for (int ch = 0; ch < kNumChannels; ++ch) c[ch * plane] = 0.0f;
                continue;
            }
            const SegmenterPoint &p = points[static_cast<std::size_t>(o)];
            c[kRange * plane] = out.range[static_cast<std::size_t>(o)];
            c[kX * plane] = p.x;
            c[kY * plane] = p.y;
            c[kZ * plane] = p.z;
            c[kRemission * plane] = p.remission;
        }
    });
}

/// One class per point from one class per pixel (`pixel_class`, H x W; only owned pixels are
/// read). Owners take their pixel's class; the others vote (see the top of the file); when no
/// neighbour is within the cutoff, the one nearest in range decides (their own pixel is always a
/// candidate, so every projected point gets a class). Points without a pixel get -1.
inline void backProject(const RangeProjection &proj,
                        const std::int32_t *pixel_class,
                        int num_classes,
                        const BackProjectionSetting &s,
                        std::vector<std::int32_t> &point_class,
                        const ForRange &for_range = serialForRange) {
    const int H = proj.height, W = proj.width, half = s.window / 2;
    const std::size_t n = proj.pixel.size();
    const std::size_t k_max = static_cast<std::size_t>(std::max(s.k, 1));
    point_class.assign(n, -1);
    for_range(n, [&](std::size_t begin, std::size_t end) {
        // The k nearest candidates in range, kept sorted by insertion (k is small, the window too).
        std::vector<std::pair<float, std::int32_t>> best(k_max + 1);
        std::vector<int> votes(static_cast<std::size_t>(std::max(num_classes, 1)), 0);
        for (std::size_t i = begin; i < end; ++i) {
            const std::int32_t pix = proj.pixel[i];
            if (pix < 0) continue;
            if (proj.owner[static_cast<std::size_t>(pix)] == static_cast<std::int32_t>(i)) {
                point_class[i] = pixel_class[pix];
                continue;
            }
            const int v0 = pix / W, u0 = pix % W;
            const float ri = proj.range[i];
            std::size_t count = 0;
            for (int dv = -half; dv <= half; ++dv) {
                const int v = v0 + dv;
                if (v < 0 || v >= H) continue;
                // The range plane of the image: > 0 exactly where a point owns the pixel.
                const float *row = proj.channels.data() + static_cast<std::size_t>(v) * W;
                for (int du = -half; du <= half; ++du) {
                    int u = u0 + du;  // azimuth wraps around
                    u = u < 0 ? u + W : (u >= W ? u - W : u);
                    if (!(row[u] > 0.0f)) continue;
                    const float d = std::abs(row[u] - ri);
                    if (count == k_max && !(d < best[k_max - 1].first)) continue;
                    std::size_t j = count < k_max ? count++ : k_max - 1;
                    // Strictly nearer moves up: equal distances keep the scan order of the window.
                    for (; j > 0 && d < best[j - 1].first; --j) best[j] = best[j - 1];
                    best[j] = {d, pixel_class[v * W + u]};
                }
            }
            std::int32_t winner = best[0].second;  // nearest in range: the fallback
            int winner_votes = 0;
            std::fill(votes.begin(), votes.end(), 0);
            for (std::size_t j = 0; j < count && best[j].first <= s.cutoff; ++j) {
                const std::int32_t c = best[j].second;
                if (c < 0 || c >= num_classes) continue;
                // Strictly more votes wins, so ties go to the class met first (the nearer).
                if (++votes[static_cast<std::size_t>(c)] > winner_votes) {
                    winner_votes = votes[static_cast<std::size_t>(c)];
                    winner = c;
                }
            }
            point_class[i] = winner;
        }
    });
}

}  // namespace sage_icp::onnx

// Registers a scan of a small yard against itself seen 0.3 m further along x; exits 0 when
// recovered.
#include <cmath>
#include <cstdio>
#include <vector>

#include "sage_icp/sage_icp.hpp"

struct MyPoint {  // any struct with x, y, z works; a `label` member is picked up too
    float x, y, z;
    std::uint32_t label;
};

// A walled yard with a few posts, sampled irregularly, as seen from x = dx.
std::vector<MyPoint> yard(float dx) {
    std::vector<MyPoint> pts;
    std::uint32_t state = 12345u;
    const auto next = [&state] {  // a tiny LCG: deterministic on every platform
        state = state * 1664525u + 1013904223u;
        return static_cast<float>(state >> 8) / 16777216.0f;
    };
    for (int i = 0; i < 20000; ++i) {
        const float a = 6.2831853f * next(), h = -1.5f + 4.0f * next();
        const float r = 9.0f + 3.0f * std::cos(a) + std::sin(2.0f * a);
        pts.push_back({r * std::cos(a) - dx, r * std::sin(a), h, 50});
        pts.push_back({16.0f * next() - 8.0f - dx, 12.0f * next() - 6.0f, -1.6f, 40});
        const int post = i % 5;
        const float b = 6.2831853f * next();
        pts.push_back({-4.0f + 2.5f * static_cast<float>(post) + 0.2f * std::cos(b) - dx,
                       (post % 2 ? 3.0f : -2.0f) + 0.2f * std::sin(b), h, 80});
    }
    return pts;
}

int main() {
    sage_icp::KissICP<MyPoint> icp;
    icp.registerFrame(yard(0.0f));
    const auto result = icp.registerFrame(yard(0.3f));
    const double x = result.pose.translation().x();
    std::printf("recovered x = %.4f m (expected 0.3), status %s\n", x,
                sage_icp::toString(result.status));
    return std::abs(x - 0.3) < 0.01 ? 0 : 1;
}

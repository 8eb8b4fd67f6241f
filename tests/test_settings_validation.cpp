// Settings validation (issue 16): every invalid setting of every policy and of the pipeline is
// refused when the policy or pipeline is constructed, with a std::invalid_argument whose message
// reads "<header>: <setting> must be ..., got <value>"; boundary values that are valid construct.
//
// Each Setting type has one list of probes (a setting, the values it refuses, the boundary values
// it accepts). The same lists run against each policy on its own and against every preset
// composition, so a setting added to a Setting without a probe is the only way to miss a check.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "sage_icp/presets.hpp"

using namespace sage_icp;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class S>
struct Tag {};

/// One setting of a Setting struct S.
template <class S>
struct Probe {
    std::string header;  ///< the message must contain "<header>: <name> "
    std::string name;
    std::function<void(S &, double)> set;
    std::vector<double> invalid;
    std::vector<double> valid;
    /// Refused only where the pipeline's max_range is known (int voxel index range).
    bool needs_pipeline = false;
};

/// A probe of the field get(s), whatever its arithmetic type.
template <class S, class Get>
Probe<S> probe(const std::string &header,
               const std::string &name,
               Get get,
               std::vector<double> invalid,
               std::vector<double> valid,
               bool needs_pipeline = false) {
    const auto set = [get](S &s, double v) {
        auto &field = get(s);
        field = static_cast<std::remove_reference_t<decltype(field)>>(v);
    };
    return {header, name, set, std::move(invalid), std::move(valid), needs_pipeline};
}

// ---- The probes of each Setting type. Settings without probes (IgnoreLabels,
// UniformVoxelDownsample: empty Settings) fall to the template.

template <class S>
std::vector<Probe<S>> probes(Tag<S>) {
    static_assert(std::is_empty_v<S>, "a Setting with members needs its probes here");
    return {};
}

std::vector<Probe<PipelineSetting>> probes(Tag<PipelineSetting>) {
    using S = PipelineSetting;
    const char *pre = "preprocessing.hpp", *pipe = "pipeline.hpp", *thr = "adaptive_threshold.hpp",
               *reg = "registration.hpp", *ali = "alignment_check.hpp", *start = "start_search.hpp";
    // clang-format off
    return {
        probe<S>(pre, "max_range", [](S &s) -> auto & { return s.preprocess.max_range; },
                 {0.0, -1.0, kNaN, kInf}, {1e-3, 1e6}),
        probe<S>(pre, "min_range", [](S &s) -> auto & { return s.preprocess.min_range; },
                 {-1.0, kNaN, kInf}, {0.0}),
        // min_range as a fraction of max_range: at or above it is refused.
        {pre, "min_range",
         [](S &s, double v) { s.preprocess.min_range = v * s.preprocess.max_range; },
         {1.0, 2.0}, {0.999}},
        probe<S>(pipe, "voxel_size", [](S &s) -> auto & { return s.voxel_size; },
                 {-0.5, kNaN, kInf}, {0.0, 1e-3}),
        // voxel_size as a fraction of max_range: max_range / voxel_size must stay below 2^30.
        {pipe, "voxel_size",
         [](S &s, double v) { s.voxel_size = v * s.preprocess.max_range; },
         {1e-10}, {1e-9}},
        probe<S>(thr, "initial_threshold", [](S &s) -> auto & { return s.threshold.initial_threshold; },
                 {0.0, -1.0, kNaN, kInf}, {1e-6}),
        probe<S>(thr, "min_motion", [](S &s) -> auto & { return s.threshold.min_motion; },
                 {-0.1, kNaN, kInf}, {0.0}),
        probe<S>(reg, "max_iterations", [](S &s) -> auto & { return s.registration.max_iterations; },
                 {0.0, -1.0}, {1.0}),
        probe<S>(reg, "convergence", [](S &s) -> auto & { return s.registration.convergence; },
                 {0.0, -1.0, kNaN, kInf}, {1e-12}),
        probe<S>(ali, "min_information", [](S &s) -> auto & { return s.alignment.min_information; },
                 {-0.01, kNaN, kInf}, {0.0}),
        probe<S>(ali, "min_overlap", [](S &s) -> auto & { return s.alignment.min_overlap; },
                 {-0.1, 1.1, kNaN, kInf}, {0.0, 1.0}),
        probe<S>(ali, "max_samples", [](S &s) -> auto & { return s.alignment.max_samples; },
                 {0.0}, {1.0}),
        probe<S>(ali, "radius", [](S &s) -> auto & { return s.alignment.radius; },
                 {-1.0, kNaN, kInf}, {0.0}),
        probe<S>(ali, "min_neighbours", [](S &s) -> auto & { return s.alignment.min_neighbours; },
                 {0.0}, {1.0}),
        probe<S>(ali, "max_linearity", [](S &s) -> auto & { return s.alignment.max_linearity; },
                 {-0.1, 1.5, kNaN}, {0.0, 1.0}),
        probe<S>(ali, "noise", [](S &s) -> auto & { return s.alignment.noise; },
                 {0.0, -1.0, kNaN, kInf}, {1e-9}),
        probe<S>(start, "max_step", [](S &s) -> auto & { return s.start_search.max_step; },
                 {-0.1, kNaN, kInf}, {0.0, 10.0}),
        probe<S>(pipe, "num_threads", [](S &s) -> auto & { return s.num_threads; },
                 {-1.0}, {0.0, 1.0}),
    };
    // clang-format on
}

std::vector<Probe<DynamicRemovalSetting>> probes(Tag<DynamicRemovalSetting>) {
    using S = DynamicRemovalSetting;
    const char *rdi = "dynamic_instance_removal.hpp";
    // clang-format off
    return {
        probe<S>(rdi, "cluster_tolerance", [](S &s) -> auto & { return s.cluster_tolerance; },
                 {0.0, -1.0, kNaN, kInf}, {1e-3}),
        // Cells of cluster_tolerance / sqrt(3) within the presets' 100 m must index as int.
        probe<S>(rdi, "cluster_tolerance", [](S &s) -> auto & { return s.cluster_tolerance; },
                 {1e-8}, {1e-6}, true),
        probe<S>(rdi, "min_cluster_size", [](S &s) -> auto & { return s.min_cluster_size; },
                 {0.0, -5.0}, {1.0}),
        probe<S>(rdi, "search_radius", [](S &s) -> auto & { return s.search_radius; },
                 {0.0, -1.0, kNaN, kInf}, {1e-3}),
        probe<S>(rdi, "search_radius", [](S &s) -> auto & { return s.search_radius; },
                 {1e-8}, {1e-6}, true),
        probe<S>(rdi, "max_search_radius", [](S &s) -> auto & { return s.max_search_radius; },
                 {kNaN, kInf}, {0.0, 0.5}),  // <= search_radius: no widening
        probe<S>(rdi, "theta0", [](S &s) -> auto & { return s.theta0; },
                 {-0.1, 1.1, kNaN}, {0.0, 1.0}),
        probe<S>(rdi, "reference_radius", [](S &s) -> auto & { return s.reference_radius; },
                 {0.0, -1.0, kNaN, kInf}, {1e-3}),
        probe<S>(rdi, "reference_radius", [](S &s) -> auto & { return s.reference_radius; },
                 {1e-8}, {1e-6}, true),
        probe<S>(rdi, "motion_gate", [](S &s) -> auto & { return s.motion_gate; },
                 {0.0, -1.0, kNaN, kInf}, {1e-3}),
        probe<S>(rdi, "motion_gate", [](S &s) -> auto & { return s.motion_gate; },
                 {1e-8}, {1e-6}, true),
        probe<S>(rdi, "min_support", [](S &s) -> auto & { return s.min_support; },
                 {-0.1, 1.1, kNaN}, {0.0, 1.0}),
    };
    // clang-format on
}

std::vector<Probe<SemanticKittiLabels::Setting>> probes(Tag<SemanticKittiLabels::Setting>) {
    using S = SemanticKittiLabels::Setting;
    return {probe<S>("semantic_kitti_labels.hpp", "label_range",
                     [](S & s) -> auto & { return s.label_range; }, {-1.0, kNaN, kInf},
                     {0.0, 1e6})};
}

std::vector<Probe<ClassWiseVoxelDownsample::Setting>> probes(
    Tag<ClassWiseVoxelDownsample::Setting>) {
    using S = ClassWiseVoxelDownsample::Setting;
    std::vector<Probe<S>> out;
    const auto groups = static_cast<std::size_t>(SemanticKittiLabels().numGroups());
    for (std::size_t g = 0; g < groups; ++g) {
        out.push_back(probe<S>(
            "class_wise_voxel_downsample.hpp", "voxel_sizes[" + std::to_string(g) + "]",
            [g](S & s) -> auto & { return s.voxel_sizes.at(g); }, {0.0, -1.0, kNaN, kInf}, {1e-3}));
    }
    return out;
}

/// The same-beam penalty's settings inside the association Setting S (same_beam.hpp).
template <class S>
std::vector<Probe<S>> sameBeamProbes() {
    // clang-format off
    return {
        probe<S>("same_beam.hpp", "factor", [](S &s) -> auto & { return s.same_beam.factor; },
                 {0.999, 0.0, -1.0, kNaN, kInf}, {1.0, 2.0}),
        probe<S>("same_beam.hpp", "tolerance_deg",
                 [](S &s) -> auto & { return s.same_beam.tolerance_deg; },
                 {0.0, -0.1, kNaN, kInf}, {1e-6, 0.1}),
    };
    // clang-format on
}

std::vector<Probe<NearestNeighbor::Setting>> probes(Tag<NearestNeighbor::Setting>) {
    return sameBeamProbes<NearestNeighbor::Setting>();
}

std::vector<Probe<SemanticNearestNeighbor::Setting>> probes(Tag<SemanticNearestNeighbor::Setting>) {
    using S = SemanticNearestNeighbor::Setting;
    std::vector<Probe<S>> out = sameBeamProbes<S>();
    out.push_back(probe<S>("semantic_nearest_neighbor.hpp", "gamma0",
                           [](S & s) -> auto & { return s.gamma0; },
                           {0.0, -0.5, 1.0000001, kNaN, kInf}, {1e-9, 1.0}));
    return out;
}

std::vector<Probe<VoxelHashMap::Setting>> probes(Tag<VoxelHashMap::Setting>) {
    using S = VoxelHashMap::Setting;
    const char *h = "voxel_hash_map.hpp";
    // clang-format off
    return {
        probe<S>(h, "voxel_size", [](S &s) -> auto & { return s.voxel_size; },
                 {-1.0, kNaN, kInf}, {0.0, 1e-3}),
        probe<S>(h, "max_points_per_voxel", [](S &s) -> auto & { return s.max_points_per_voxel; },
                 {0.0, -3.0}, {1.0}),
        probe<S>(h, "max_distance", [](S &s) -> auto & { return s.max_distance; },
                 {-1.0, kNaN, kInf}, {0.0, 1e-3}),
        probe<S>(h, "spacing", [](S &s) -> auto & { return s.spacing; },
                 {-1.0, kNaN, kInf}, {0.0, 10.0}),
    };
    // clang-format on
}

std::vector<Probe<AdaptiveVoxelMap::Setting>> probes(Tag<AdaptiveVoxelMap::Setting>) {
    using S = AdaptiveVoxelMap::Setting;
    const char *h = "adaptive_voxel_map.hpp";
    // clang-format off
    return {
        probe<S>(h, "voxel_size", [](S &s) -> auto & { return s.voxel_size; },
                 {-1.0, kNaN, kInf}, {0.0, 1e-3}),
        probe<S>(h, "n1", [](S &s) -> auto & { return s.n1; }, {0.0, -1.0}, {1.0}),
        // n2 relative to n1: below it is refused, equal is the boundary.
        {h, "n2", [](S &s, double v) { s.n2 = s.n1 + static_cast<int>(v); }, {-1.0, -100.0}, {0.0}},
        probe<S>(h, "max_distance", [](S &s) -> auto & { return s.max_distance; },
                 {-1.0, kNaN, kInf}, {0.0, 1e-3}),
        probe<S>(h, "spacing", [](S &s) -> auto & { return s.spacing; },
                 {-1.0, kNaN, kInf}, {0.0, 10.0}),
    };
    // clang-format on
}

// ---- Running the probes.

std::string show(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

/// what() of the std::invalid_argument that make() throws, or a note saying what happened instead.
template <class Make>
std::string refusal(const Make &make) {
    try {
        make();
    } catch (const std::invalid_argument &e) {
        return e.what();
    } catch (const std::exception &e) {
        return std::string("(not a std::invalid_argument: ") + e.what() + ")";
    }
    return "(accepted)";
}

/// make(s) must throw std::invalid_argument whose message names "<header>: <name> ".
template <class S, class Make>
void expectRefused(const Make &make,
                   const S &s,
                   const std::string &header,
                   const std::string &name) {
    CHECK_THAT(refusal([&] { make(s); }), Catch::Contains(header + ": " + name + " "));
}

/// Every probe's invalid values are refused and its valid values accepted by make(modified base).
template <class S, class Make>
void checkProbes(const std::string &what,
                 const std::vector<Probe<S>> &list,
                 const S &base,
                 const Make &make,
                 bool in_pipeline) {
    for (const Probe<S> &p : list) {
        if (p.needs_pipeline && !in_pipeline) continue;
        for (double v : p.invalid) {
            INFO(what << ": " << p.name << " = " << show(v));
            S s = base;
            p.set(s, v);
            expectRefused(make, s, p.header, p.name);
        }
        for (double v : p.valid) {
            INFO(what << ": " << p.name << " = " << show(v) << " (valid)");
            S s = base;
            p.set(s, v);
            CHECK_NOTHROW(make(s));
        }
    }
}

/// The probes of Setting S, applied to the member `member` of a Config.
template <class Config, class S>
std::vector<Probe<Config>> lifted(S Config::*member) {
    std::vector<Probe<Config>> out;
    for (const Probe<S> &p : probes(Tag<S>())) {
        const auto set = p.set;
        out.push_back({p.header, p.name, [set, member](Config &c, double v) { set(c.*member, v); },
                       p.invalid, p.valid, p.needs_pipeline});
    }
    return out;
}

/// Every probe of every Setting of the composition Pipeline, on the configuration `base`.
template <class Pipeline>
void checkComposition(const std::string &what, const typename Pipeline::Config &base) {
    using Config = typename Pipeline::Config;
    CHECK_NOTHROW(Pipeline(base));
    std::vector<Probe<Config>> all;
    for (auto &&list :
         {lifted(&Config::pipeline), lifted(&Config::dynamic_removal), lifted(&Config::labels),
          lifted(&Config::downsample), lifted(&Config::association), lifted(&Config::map)}) {
        all.insert(all.end(), list.begin(), list.end());
    }
    CHECK(all.size() >= probes(Tag<PipelineSetting>()).size());
    checkProbes(
        what, all, base, [](const Config &c) { Pipeline pipeline(c); }, true);
}

using Point = Eigen::Vector3d;

}  // namespace

TEST_CASE("settings: each policy refuses every invalid setting by name, accepts boundary values",
          "[settings]") {
    checkProbes(
        "VoxelHashMap", probes(Tag<VoxelHashMap::Setting>()), VoxelHashMap::Setting(),
        [](const VoxelHashMap::Setting &s) { VoxelHashMap map(s, 1.0, 100.0); }, false);
    checkProbes(
        "AdaptiveVoxelMap", probes(Tag<AdaptiveVoxelMap::Setting>()), AdaptiveVoxelMap::Setting(),
        [](const AdaptiveVoxelMap::Setting &s) { AdaptiveVoxelMap map(s, 1.0, 100.0); }, false);
    checkProbes(
        "ClassWiseVoxelDownsample", probes(Tag<ClassWiseVoxelDownsample::Setting>()),
        ClassWiseVoxelDownsample::Setting(),
        [](const ClassWiseVoxelDownsample::Setting &s) { ClassWiseVoxelDownsample d(s); }, false);
    checkProbes(
        "SemanticNearestNeighbor", probes(Tag<SemanticNearestNeighbor::Setting>()),
        SemanticNearestNeighbor::Setting(),
        [](const SemanticNearestNeighbor::Setting &s) { SemanticNearestNeighbor a(s); }, false);
    checkProbes(
        "SemanticKittiLabels", probes(Tag<SemanticKittiLabels::Setting>()),
        SemanticKittiLabels::Setting(),
        [](const SemanticKittiLabels::Setting &s) { SemanticKittiLabels l(s); }, false);
    checkProbes(
        "detectDynamicInstances", probes(Tag<DynamicRemovalSetting>()), DynamicRemovalSetting(),
        [](const DynamicRemovalSetting &s) {
            detectDynamicInstances(LabelledCloud(), SemanticKittiLabels(), s);
        },
        false);
    checkProbes(
        "NearestNeighbor", probes(Tag<NearestNeighbor::Setting>()), NearestNeighbor::Setting(),
        [](const NearestNeighbor::Setting &s) { NearestNeighbor a(s); }, false);
    // The policies whose Setting is empty have nothing to refuse.
    CHECK(probes(Tag<IgnoreLabels::Setting>()).empty());
    CHECK(probes(Tag<UniformVoxelDownsample::Setting>()).empty());
    CHECK_NOTHROW(IgnoreLabels(IgnoreLabels::Setting()));
    CHECK_NOTHROW(UniformVoxelDownsample(UniformVoxelDownsample::Setting()));
    // An empty voxel_sizes is the class-wise downsampler's "every group at the pipeline's size".
    ClassWiseVoxelDownsample::Setting inherit;
    inherit.voxel_sizes.clear();
    CHECK_NOTHROW(ClassWiseVoxelDownsample(inherit));
}

TEST_CASE("settings: every preset composition refuses every invalid setting at construction",
          "[settings]") {
    const PresetOptions options;
    {
        KissICP<Point>::Config kiss;
        kiss.pipeline = pipelineSetting(options);
        checkComposition<KissICP<Point>>("kiss", kiss);
        kiss.map.spacing = kKissSpacedSpacing;
        checkComposition<KissICP<Point>>("kiss-spaced", kiss);
        kiss.map.spacing = 0.0;
        kiss.association.same_beam.factor = kSameBeamFactor;
        checkComposition<KissICP<Point>>("kiss-beam", kiss);
    }
    const std::pair<const char *, SemanticParameters> parameters[] = {
        {"robust", robustParameters()},
        {"paper", kittiOdometryParameters()},
        {"kitti360", kitti360Parameters()}};
    for (const auto &[name, params] : parameters) {
        checkComposition<SageICP<Point>>(std::string("sage ") + name,
                                         semanticConfig<SageICP<Point>>(options, params));
    }
    const SemanticParameters robust = robustParameters();
    checkComposition<SageNoSS<Point>>("sage-no-ss",
                                      semanticConfig<SageNoSS<Point>>(options, robust));
    checkComposition<SageNoSAA<Point>>("sage-no-saa",
                                       semanticConfig<SageNoSAA<Point>>(options, robust));
    checkComposition<SageNoAVM<Point>>("sage-no-avm",
                                       semanticConfig<SageNoAVM<Point>>(options, robust));
}

TEST_CASE("settings: what PresetOptions carries is refused for every configuration name",
          "[settings]") {
    struct Case {
        const char *subject;
        std::function<void(PresetOptions &)> change;
    };
    const Case refused[] = {
        {"preprocessing.hpp: max_range ", [](PresetOptions &o) { o.max_range = -1.0; }},
        {"preprocessing.hpp: max_range ", [](PresetOptions &o) { o.max_range = kInf; }},
        {"preprocessing.hpp: min_range ", [](PresetOptions &o) { o.min_range = -1.0; }},
        {"preprocessing.hpp: min_range ", [](PresetOptions &o) { o.min_range = o.max_range; }},
        {"pipeline.hpp: num_threads ", [](PresetOptions &o) { o.num_threads = -1; }},
    };
    for (const std::string &name : configurationNames()) {
        for (const Case &c : refused) {
            INFO(name << ": " << c.subject);
            PresetOptions options;
            c.change(options);
            CHECK_THAT(refusal([&] { visitConfiguration<Point>(name, options, [](auto &) {}); }),
                       Catch::StartsWith(c.subject));
        }
        INFO(name);
        PresetOptions boundary;
        boundary.min_range = 0.0;
        boundary.num_threads = 0;
        int visited = 0;
        CHECK_NOTHROW(visitConfiguration<Point>(name, boundary, [&](auto &) { ++visited; }));
        CHECK(visited == 1);
    }
}

TEST_CASE("settings: 0 inherits the pipeline's value, and the inherited value must be valid",
          "[settings]") {
    // VoxelHashMap's voxel size and max distance default to 0: the pipeline's v and max_range.
    const VoxelHashMap inherits(VoxelHashMap::Setting(), 0.7, 50.0);
    CHECK(inherits.voxelSize() == 0.7);
    AdaptiveVoxelMap::Setting avm;
    avm.voxel_size = 0.0;
    avm.max_distance = 0.0;
    const AdaptiveVoxelMap adaptive(avm, 0.7, 50.0);
    CHECK(adaptive.voxelSize() == 0.7);
    CHECK(adaptive.maxDistance() == 50.0);
    KissICP<Point> kiss;
    CHECK(kiss.map().voxelSize() == kiss.config().pipeline.voxelSize());
    CHECK(kiss.config().pipeline.voxelSize() == 1.0);  // 0: max_range / 100

    // Built outside a pipeline, a map refuses to inherit an unusable value, and says so.
    const auto inheritsBad = [](auto make, const char *header, const char *name) {
        CHECK_THAT(refusal(make),
                   Catch::StartsWith(std::string(header) + ": " + name + " is 0 (inherit)"));
    };
    inheritsBad([] { VoxelHashMap(VoxelHashMap::Setting(), 0.0, 50.0); }, "voxel_hash_map.hpp",
                "voxel_size");
    inheritsBad([] { VoxelHashMap(VoxelHashMap::Setting(), 1.0, kNaN); }, "voxel_hash_map.hpp",
                "max_distance");
    inheritsBad([&] { AdaptiveVoxelMap(avm, -1.0, 50.0); }, "adaptive_voxel_map.hpp", "voxel_size");
    inheritsBad([&] { AdaptiveVoxelMap(avm, 1.0, 0.0); }, "adaptive_voxel_map.hpp", "max_distance");
    // An explicit value does not inherit, so the pipeline's does not matter.
    VoxelHashMap::Setting own;
    own.voxel_size = 0.5;
    own.max_distance = 20.0;
    CHECK_NOTHROW(VoxelHashMap(own, 0.0, 0.0));
}

TEST_CASE("settings: the issue's examples, max_points_per_voxel 0 and -3, are refused up front",
          "[settings]") {
    // 0 used to give a pipeline that stays at first_frame forever, -3 a std::length_error from
    // reserve on the first frame.
    for (const int n : {0, -3}) {
        KissICP<Point>::Config config;
        config.map.max_points_per_voxel = n;
        CHECK(refusal([&] { KissICP<Point> kiss(config); }) ==
              "voxel_hash_map.hpp: max_points_per_voxel must be >= 1, got " + std::to_string(n));
    }
}

TEST_CASE("settings: refused values are printed as given", "[settings]") {
    CHECK(detail::settingValue(0.1) == "0.1");
    CHECK(detail::settingValue(1.0000001) == "1.0000001");
    CHECK(detail::settingValue(-3.0) == "-3");
    CHECK(detail::settingValue(1e-9) == "1e-09");
    CHECK(detail::settingValue(kInf) == "inf");
    CHECK(detail::settingValue(kNaN).find("nan") != std::string::npos);
    CHECK(detail::settingValue(-3LL) == "-3");
    SemanticNearestNeighbor::Setting s;
    s.gamma0 = 1.5;
    CHECK_THROWS_WITH(SemanticNearestNeighbor(s),
                      "semantic_nearest_neighbor.hpp: gamma0 must be in (0, 1], got 1.5");
}

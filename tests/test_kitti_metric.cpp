// The KITTI odometry metric against what the official devkit prints (EXPECTED.md, every row),
// hand-computable trajectories, its invariances, and the sage_icp_eval command line.
#include <sys/wait.h>
#include <unistd.h>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "sage_icp/eval/kitti_metric.hpp"
#include "sage_icp/io/kitti.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
namespace eval = sage_icp::eval;
using Catch::Contains;

namespace {

struct ReferenceRow {
    std::string result, ground_truth, label;
    double t_percent = 0.0, r_deg = 0.0;
    std::size_t segments = 0;
};

std::string trim(const std::string &s) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

/// The table rows of EXPECTED.md (header and separator skipped).
std::vector<ReferenceRow> readExpected(const fs::path &file) {
    std::ifstream in(file);
    std::vector<ReferenceRow> rows;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] != '|') continue;
        std::vector<std::string> cells;
        std::stringstream ss(line.substr(1));
        for (std::string cell; std::getline(ss, cell, '|');) cells.push_back(trim(cell));
        if (cells.size() < 5 || cells[0] == "result" || cells[0].rfind("---", 0) == 0) continue;
        ReferenceRow row;
        row.label = cells[0];
        if (!cells[1].empty()) row.result = cells[0], row.ground_truth = cells[1];
        row.t_percent = std::stod(cells[2]);
        row.r_deg = std::stod(cells[3]);
        row.segments = std::stoul(cells[4]);
        rows.push_back(row);
    }
    return rows;
}

/// gt_i = identity rotation, moving `step` metres along x per frame.
eval::Trajectory straightLine(std::size_t n, double step) {
    eval::Trajectory poses(n, Eigen::Isometry3d::Identity());
    for (std::size_t i = 0; i < n; ++i) poses[i].translation() = Eigen::Vector3d(step * i, 0, 0);
    return poses;
}

/// Runs a shell command; returns its exit code and leaves stdout / stderr in the given files.
int run(const std::string &command, const fs::path &out, const fs::path &err) {
    const int status =
        std::system((command + " >'" + out.string() + "' 2>'" + err.string() + "'").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path &file) {
    std::ifstream in(file);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("the metric reproduces every row of the devkit reference", "[metric][data]") {
    SAGE_ICP_REQUIRE_DATA("metric-reference/EXPECTED.md");
    const fs::path ref_dir = sage_icp::test::dataDir() / "metric-reference";
    const std::vector<ReferenceRow> rows = readExpected(ref_dir / "EXPECTED.md");
    REQUIRE(rows.size() >= 5);  // 4 pairs + the pooled row when this test was written

    std::map<std::string, std::vector<eval::SegmentError>> by_gt_stem;
    std::size_t checked = 0;
    for (const ReferenceRow &row : rows) {
        if (row.result.empty()) continue;
        INFO(row.result << " vs " << row.ground_truth);
        const auto gt = sage_icp::io::readKittiPoses(ref_dir / row.ground_truth);
        const auto result = sage_icp::io::readKittiPoses(ref_dir / row.result);
        const auto errors = eval::sequenceErrors(gt, result);
        const eval::MetricSummary s = eval::summarize(errors);
        CHECK(s.segments == row.segments);
        CHECK(std::abs(s.translation_error_percent - row.t_percent) < 1e-4);
        CHECK(std::abs(s.rotation_error_deg_per_100m - row.r_deg) < 1e-4);
        auto &pool = by_gt_stem[fs::path(row.ground_truth).stem().string()];
        pool.insert(pool.end(), errors.begin(), errors.end());
        ++checked;
    }
    // Pooled rows read "09 and 10 pooled (...)": the mean over all segments of those sequences.
    for (const ReferenceRow &row : rows) {
        if (!row.result.empty()) continue;
        INFO(row.label);
        const std::regex sequence_ids("\\b(\\d\\d)\\b(?=.*pooled)");
        std::vector<eval::SegmentError> pooled;
        std::size_t sequences = 0;
        for (std::sregex_iterator it(row.label.begin(), row.label.end(), sequence_ids), end;
             it != end; ++it) {
            REQUIRE(by_gt_stem.count((*it)[1].str()) == 1);
            const auto &errors = by_gt_stem[(*it)[1].str()];
            pooled.insert(pooled.end(), errors.begin(), errors.end());
            ++sequences;
        }
        REQUIRE(sequences >= 2);
        const eval::MetricSummary s = eval::summarize(pooled);
        CHECK(s.segments == row.segments);
        CHECK(std::abs(s.translation_error_percent - row.t_percent) < 1e-4);
        CHECK(std::abs(s.rotation_error_deg_per_100m - row.r_deg) < 1e-4);
        ++checked;
    }
    CHECK(checked == rows.size());  // no row left unchecked
}

TEST_CASE("evaluatePooled is the mean over the segments of all pairs", "[metric][data]") {
    SAGE_ICP_REQUIRE_DATA("metric-reference/example_1/10.txt");
    const fs::path data = sage_icp::test::dataDir();
    std::vector<eval::TrajectoryPair> pairs;
    for (const char *id : {"09", "10"}) {
        pairs.push_back(
            {sage_icp::io::readKittiPoses(data / "kitti/poses" / (std::string(id) + ".txt")),
             sage_icp::io::readKittiPoses(data / "metric-reference/example_1" /
                                          (std::string(id) + ".txt"))});
    }
    const eval::MetricSummary a =
        eval::summarize(eval::sequenceErrors(pairs[0].ground_truth, pairs[0].result));
    const eval::MetricSummary b =
        eval::summarize(eval::sequenceErrors(pairs[1].ground_truth, pairs[1].result));
    const eval::MetricSummary pooled = eval::evaluatePooled(pairs);
    REQUIRE(pooled.segments == a.segments + b.segments);
    const double wa = static_cast<double>(a.segments) / pooled.segments;
    CHECK(pooled.translation_error_percent ==
          Approx(wa * a.translation_error_percent + (1 - wa) * b.translation_error_percent));
    CHECK(pooled.rotation_error_deg_per_100m ==
          Approx(wa * a.rotation_error_deg_per_100m + (1 - wa) * b.rotation_error_deg_per_100m));
}

TEST_CASE("identical trajectories have zero error, also under a rigid change of frame",
          "[metric][data]") {
    SAGE_ICP_REQUIRE_DATA("kitti/poses/00.txt");
    const auto gt = sage_icp::io::readKittiPoses(sage_icp::test::dataDir() / "kitti/poses/00.txt");
    const eval::MetricSummary same = eval::evaluatePooled({{gt, gt}});
    CHECK(same.segments == 3283);
    CHECK(same.translation_error_percent < 1e-9);
    CHECK(same.rotation_error_deg_per_100m < 1e-5);

    // Relative metric: T * G_i for a constant rigid T (a different world frame) changes nothing.
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.8, Eigen::Vector3d(0.2, -1.0, 0.4).normalized()).matrix();
    T.translation() = Eigen::Vector3d(120.0, -35.0, 4.0);
    eval::Trajectory moved = gt;
    for (auto &P : moved) P = T * P;
    const eval::MetricSummary relative = eval::evaluatePooled({{gt, moved}});
    CHECK(relative.segments == same.segments);
    CHECK(relative.translation_error_percent < 1e-8);
    CHECK(relative.rotation_error_deg_per_100m < 1e-5);
    CHECK(eval::finalPositionError(gt, moved) > 10.0);  // the absolute error does see T
}

TEST_CASE("segments, lengths and errors on hand-computable trajectories", "[metric]") {
    // 1000 frames 1 m apart: a segment of length L from frame f ends at the first frame whose
    // distance *exceeds* L, f + L + 1, so it spans L + 1 metres. Starts every 10 frames with
    // f + L + 1 <= 999: 90, 80, ..., 20 segments for L = 100 .. 800, 440 in total.
    const eval::Trajectory gt = straightLine(1000, 1.0);
    const auto dist = eval::trajectoryDistances(gt);
    CHECK(dist.back() == Approx(999.0));
    CHECK(*eval::lastFrameFromSegmentLength(dist, 10, 100.0) == 111);
    CHECK_FALSE(eval::lastFrameFromSegmentLength(dist, 900, 100.0).has_value());

    // A result that overestimates every step by 1 %: t_err = 0.01 (L + 1) / L per segment.
    const eval::Trajectory result = straightLine(1000, 1.01);
    const auto errors = eval::sequenceErrors(gt, result);
    REQUIRE(errors.size() == 440);
    double expected_t = 0.0;
    for (const auto &e : errors) {
        CHECK(e.last_frame == e.first_frame + static_cast<std::size_t>(e.length) + 1);
        CHECK(e.translation_error == Approx(0.01 * (e.length + 1) / e.length));
        CHECK(e.rotation_error == Approx(0.0).margin(1e-12));
        expected_t += 0.01 * (e.length + 1) / e.length;
    }
    const eval::MetricSummary s = eval::summarize(errors);
    CHECK(s.translation_error_percent == Approx(100.0 * expected_t / 440));

    const auto table = eval::perLengthTable(errors);
    REQUIRE(table.size() == 8);
    for (std::size_t k = 0; k < table.size(); ++k) {
        CHECK(table[k].length == 100.0 * (k + 1));
        CHECK(table[k].errors.segments == 90 - 10 * k);
        CHECK(table[k].errors.translation_error_percent ==
              Approx(100.0 * 0.01 * (table[k].length + 1) / table[k].length));
    }

    // A result that turns by eps per frame: the rotation error over L + 1 steps is (L + 1) eps.
    const double eps = 1e-4;
    eval::Trajectory turning(1000, Eigen::Isometry3d::Identity());
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = Eigen::AngleAxisd(eps, Eigen::Vector3d::UnitZ()).matrix();
    step.translation() = Eigen::Vector3d(1.0, 0.0, 0.0);
    for (std::size_t i = 1; i < turning.size(); ++i) turning[i] = turning[i - 1] * step;
    for (const auto &e : eval::sequenceErrors(gt, turning)) {
        CHECK(e.rotation_error == Approx((e.length + 1) * eps / e.length).epsilon(1e-6));
    }

    CHECK(eval::finalPositionError(gt, result) == Approx(9.99));
}

TEST_CASE("short trajectories give no segments and bad inputs are rejected", "[metric]") {
    const eval::Trajectory gt = straightLine(100, 0.99);  // 98 m of path
    const eval::MetricSummary s = eval::evaluatePooled({{gt, gt}});
    CHECK(s.segments == 0);
    CHECK(std::isnan(s.translation_error_percent));
    CHECK(std::isnan(s.rotation_error_deg_per_100m));
    for (const auto &row : eval::perLengthTable({})) CHECK(row.errors.segments == 0);

    CHECK_THROWS_WITH(eval::sequenceErrors(gt, straightLine(99, 1.0)),
                      Contains("100 poses") && Contains("99"));
    CHECK_THROWS_AS(eval::sequenceErrors({}, {}), std::invalid_argument);
    CHECK_THROWS_AS(eval::finalPositionError(gt, straightLine(3, 1.0)), std::invalid_argument);
    eval::Trajectory broken = gt;
    broken[5].translation().x() = std::nan("");
    CHECK_THROWS_WITH(eval::sequenceErrors(gt, broken), Contains("pose 5"));
}

TEST_CASE("sage_icp_eval prints the table and the pooled summary line", "[metric][cli][data]") {
    const fs::path exe = fs::path(SAGE_ICP_BINARY_DIR) / "examples" / "sage_icp_eval";
    if (!fs::exists(exe)) {
        WARN("SKIPPED: " << exe.string() << " not built (SAGE_ICP_BUILD_EXAMPLES=OFF?)");
        return;
    }
    SAGE_ICP_REQUIRE_DATA("metric-reference/example_1/10.txt");
    const fs::path data = sage_icp::test::dataDir();
    const fs::path tmp =
        fs::temp_directory_path() / ("sage_icp_eval_" + std::to_string(::getpid()));
    fs::create_directories(tmp);
    const fs::path out = tmp / "out.txt", err = tmp / "err.txt";
    const std::string gt10 = "'" + (data / "kitti/poses/10.txt").string() + "'";
    const std::string res10 = "'" + (data / "metric-reference/example_1/10.txt").string() + "'";
    const std::string cmd = "'" + exe.string() + "'";

    REQUIRE(run(cmd + " " + gt10 + " " + res10, out, err) == 0);
    const std::string text = slurp(out);
    CHECK_THAT(text, Contains("length_m"));
    const std::string last = text.substr(text.find_last_of('\n', text.size() - 2) + 1);
    std::smatch m;
    const std::regex line(
        "average_translation_error_percent=([0-9.]+) average_rotation_error_deg_per_100m=([0-9.]+) "
        "segments=([0-9]+)\n");
    REQUIRE(std::regex_match(last, m, line));
    CHECK(std::abs(std::stod(m[1]) - 2.293174) < 1e-4);  // EXPECTED.md, example_1/10.txt
    CHECK(std::abs(std::stod(m[2]) - 0.369345) < 1e-4);
    CHECK(m[3] == "464");

    // Too short for any 100 m segment: segments=0 and NaN averages, with a note on stderr.
    const std::string short_gt = "'" + (data / "kitti/sequences/00/poses.txt").string() + "'";
    if (fs::exists(data / "kitti/sequences/00/poses.txt")) {
        REQUIRE(run(cmd + " " + short_gt + " " + short_gt, out, err) == 0);
        CHECK_THAT(slurp(out), Contains("average_translation_error_percent=nan "
                                        "average_rotation_error_deg_per_100m=nan segments=0\n"));
        CHECK_THAT(slurp(err), Contains("no segments"));
    }

    CHECK(run(cmd, out, err) == 2);  // usage errors
    CHECK(run(cmd + " " + gt10, out, err) == 2);
    CHECK_THAT(slurp(err), Contains("usage"));
    CHECK(run(cmd + " " + gt10 + " '" + (tmp / "missing.txt").string() + "'", out, err) == 1);
    CHECK_THAT(slurp(err), Contains("missing.txt: file not found"));
    const std::string gt09 = "'" + (data / "kitti/poses/09.txt").string() + "'";
    CHECK(run(cmd + " " + gt09 + " " + res10, out, err) == 1);  // 1591 vs 1201 poses
    CHECK_THAT(slurp(err), Contains("1201 poses") && Contains("1591"));
    fs::remove_all(tmp);
}

// sage_icp_kitti INPUT (--output POSES.txt | --output-dir DIR) [--config NAME]
//                [--config-file FILE.yaml] [--first N] [--frames N]
//                [--labels gt|none|DIR|onnx:MODEL_DIR] [--max-range M] [--min-range M]
//                [--threads N] [--no-kitti-correction] [--no-deskew] [--initial-motion M]
//                [--save-map MAP.ply]                   (--help: every option, its default)
// sage_icp_kitti --dump-config NAME                     (prints preset NAME as YAML)
//
// Runs the odometry pipeline over INPUT: a KITTI-layout sequence directory, its velodyne/ folder,
// or any folder of scans in name order, all .bin (KITTI float32 x4), all .pcd (ascii / binary) or
// all .ply (ascii / binary_little_endian) (io/scan_folder.hpp). It writes KITTI-format poses in the
// frame of the sequence's poses.txt (camera 0 through calib.txt's Tr; the LiDAR frame without
// calib, as for every scan folder), relative to the first frame run (--first N: frame N). Progress
// (rate, ETA) goes to stderr: a bar on a terminal, a line every 100 frames otherwise. With ground
// truth it prints the KITTI metric (when the sequence is long enough) and the final-position
// error. The last line is always
//   frames=<n> mean_ms=<f> median_ms=<f> p95_ms=<f>
// (registration time per frame, file reading excluded). Labels: a .pcd / .ply `label` field, else
// labels/ (--labels auto and gt); --labels DIR reads DIR/<stem>.label instead (DIR a folder of the
// sequence, else a path from the working directory). Per-point times (a
// .pcd / .ply `t` or `time` field, else point_times/, the simulator's distorted sweeps) are read
// and the scans deskewed, unless --no-deskew.
// --initial-motion M: the vehicle is known to move M metres along the sensor's forward (x) axis
// between the first two frames (its speed times the frame period, e.g. from the odometer); the
// pipeline starts from that motion instead of rest (SageICP::setMotionPrior).
// --output-dir DIR (created): poses_kitti.txt and poses_tum.txt (written and flushed per frame, so
// an interrupted run keeps its poses), frames.csv (one row per frame) and, at the end,
// metrics.json, and config.yaml (the effective settings, a --config-file); a --config-file's
// top-level `out_dir:` (KISS-ICP's key) is the --output-dir when none is given. --save-map MAP.ply:
// the final local map with its labels. Every output is checked writable before the first frame.
// --config-file FILE.yaml (tool_support/yaml_config.hpp): any setting of the composition by its
// settings.hpp key; it may name the composition (`configuration: NAME`, which --config must then
// agree with). Settings apply in the order preset, file, then the flags given on the command line
// (--max-range, --min-range, --threads, --no-kitti-correction, --no-deskew).
// Exit codes: 0 success, 1 bad data or an unwritable output, 2 usage errors.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "cli.hpp"
#include "progress.hpp"
#include "sage_icp/eval/kitti_metric.hpp"
#include "sage_icp/io/kitti.hpp"
#include "sage_icp/io/ply.hpp"
#include "sage_icp/io/scan_folder.hpp"
#include "sage_icp/presets.hpp"
#include "sage_icp/segmenter.hpp"
#include "yaml_config.hpp"
#ifdef SAGE_ICP_HAVE_ONNX_SEGMENTER
#include "sage_icp_onnx/onnx_segmenter.hpp"
#endif

namespace {

namespace fs = std::filesystem;

struct Options {
    std::string sequence;
    std::string output;
    std::string output_dir;
    std::string save_map;
    std::string config = "kiss";
    bool config_given = false;  // --config on the command line (a file's configuration: must agree)
    std::string config_file;
    std::string dump_config;
    /// The settings the flags given on the command line set, each with its flag, applied last.
    std::vector<std::pair<std::string, std::pair<std::string, sage_icp::SettingValue>>> flags;
    std::string labels = "auto";  // gt when the scans have labels or <seq>/labels exists
    long frames = -1;
    long first = 0;
    sage_icp::PresetOptions preset = [] {
        sage_icp::PresetOptions p;
        p.kitti_vertical_correction = true;  // the tool's default: KITTI's 0.205 deg correction
        return p;
    }();
    bool deskew = true;
    double initial_motion = 0.0;  // [m] forward between the first two frames
};

Options parse(int argc, char **argv) {
    Options o;
    std::string names;
    for (const auto &n : sage_icp::configurationNames()) names += (names.empty() ? "" : ", ") + n;
    CLI::App app{
        "Runs LiDAR odometry over a KITTI sequence or a folder of .bin / .pcd / .ply scans "
        "and writes the poses (KITTI format; with ground truth also the KITTI metric).",
        "sage_icp_kitti"};
    sage_icp::tools::configure(app);
    app.add_option("INPUT", o.sequence,
                   "a KITTI sequence directory, its velodyne/ folder, or a folder of .bin, .pcd "
                   "or .ply scans (labels and times from the files' label and t / time fields)");
    app.add_option("--output", o.output, "KITTI pose file to write at the end");
    app.add_option("--output-dir", o.output_dir,
                   "directory (created) for poses_kitti.txt, poses_tum.txt and frames.csv, "
                   "written as the run goes, metrics.json and config.yaml (the effective "
                   "settings, readable by --config-file)");
    app.add_option("--save-map", o.save_map, "write the final local map with labels (.ply)");
    std::string table;  // presets.hpp's table, one configuration per line
    for (const auto &[name, description] : sage_icp::presetDescriptions()) {
        table +=
            "\n  " + name + std::string(name.size() < 18 ? 18 - name.size() : 1, ' ') + description;
    }
    auto *config = app.add_option("--config", o.config, "configuration, one of:" + table);
    auto *file = app.add_option(
        "--config-file", o.config_file,
        "YAML settings on top of the configuration's (keys as --dump-config prints them; a "
        "top-level 'configuration: NAME' chooses it); --max-range, --min-range, --threads, "
        "--no-kitti-correction and --no-deskew, when given, apply after the file");
    app.add_option("--dump-config", o.dump_config,
                   "print configuration NAME's settings as YAML (a --config-file) and exit")
        ->excludes(config)
        ->excludes(file);
    app.add_option("--first", o.first, "first frame to run (0-based)");
    app.add_option("--frames", o.frames, "number of frames to run (-1: all)");
    app.add_option(
        "--labels", o.labels,
        "gt (labels/ or the files' label field), none, DIR (DIR/<stem>.label; a folder of the "
        "sequence, else a path), "
        "onnx:MODEL_DIR (segment each scan), auto (gt when there are labels)");
    auto *max_range = app.add_option("--max-range", o.preset.max_range, "maximum range [m]");
    auto *min_range = app.add_option("--min-range", o.preset.min_range, "minimum range [m]");
    auto *threads = app.add_option("--threads", o.preset.num_threads, "threads (0: all cores)");
    bool no_correction = false, no_deskew = false;
    app.add_flag("--no-kitti-correction", no_correction,
                 "no 0.205 deg KITTI vertical correction (other sensors, sage_icp_sim --ideal)");
    app.add_flag("--no-deskew", no_deskew, "ignore per-point times");
    app.add_option("--initial-motion", o.initial_motion,
                   "known forward motion [m] between the first two frames");
    sage_icp::tools::parse(app, argc, argv);
    o.preset.kitti_vertical_correction = !no_correction;
    o.deskew = !no_deskew;
    o.config_given = config->count() > 0;
    if (max_range->count())
        o.flags.push_back({"--max-range", {"data.max_range", o.preset.max_range}});
    if (min_range->count())
        o.flags.push_back({"--min-range", {"data.min_range", o.preset.min_range}});
    if (threads->count()) {
        o.flags.push_back(
            {"--threads",
             {"registration.max_num_threads", static_cast<long long>(o.preset.num_threads)}});
    }
    if (no_correction) {
        o.flags.push_back({"--no-kitti-correction", {"data.kitti_vertical_correction", false}});
    }
    if (no_deskew) o.flags.push_back({"--no-deskew", {"data.deskew", false}});
    const auto configs = sage_icp::configurationNames();
    const auto known = [&](const std::string &name) {
        return std::find(configs.begin(), configs.end(), name) != configs.end();
    };
    if (!o.dump_config.empty()) {
        if (!known(o.dump_config)) {
            sage_icp::tools::usageError(app, "--dump-config: unknown configuration '" +
                                                 o.dump_config + "' (configurations: " + names +
                                                 ")");
        }
        o.config = o.dump_config;
        return o;
    }
    if (!known(o.config)) {
        sage_icp::tools::usageError(app, "--config: unknown configuration '" + o.config +
                                             "' (configurations: " + names + ")");
    }
    if (o.sequence.empty()) sage_icp::tools::usageError(app, "INPUT is required");
    if (o.output.empty() && o.output_dir.empty() && o.config_file.empty()) {
        sage_icp::tools::usageError(app, "give --output POSES.txt or --output-dir DIR");
    }
    if (o.frames == 0 || o.frames < -1)
        sage_icp::tools::usageError(app, "--frames must be positive");
    if (o.first < 0) sage_icp::tools::usageError(app, "--first must be >= 0");
    if (!std::isfinite(o.initial_motion)) {
        sage_icp::tools::usageError(app, "--initial-motion must be a finite number");
    }
    return o;
}

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    const std::size_t k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
    return v[std::min(k, v.size() - 1)];
}

double mean(const std::vector<double> &v) {
    return v.empty() ? std::nan("")
                     : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

/// Whether a composition reads labels (its LabelPolicy's uses_labels): a semantic one.
template <class Pipeline>
struct UsesLabels : std::false_type {};
template <class P, class L, class... Rest>
struct UsesLabels<sage_icp::SageICP<P, L, Rest...>> : std::bool_constant<L::uses_labels> {};

/// Opens `file` for writing (truncating) or throws naming it: the --output-dir files, written as
/// the run goes, are opened before the first frame, so an unwritable path is found at once.
std::ofstream openOutput(const fs::path &file) {
    std::ofstream out(file, std::ios::trunc);
    if (!out) throw sage_icp::io::KittiFormatError(file, "cannot open for writing");
    return out;
}

/// Checks that `file` can be written, without touching what it holds (opened for appending: an
/// earlier result survives a run that fails later); throws naming it.
void checkWritable(const fs::path &file) {
    std::ofstream out(file, std::ios::app);
    if (!out) throw sage_icp::io::KittiFormatError(file, "cannot open for writing");
}

/// Flushes `out` or throws naming `file` (a full disk shows here, not as a short file).
void flushOutput(std::ofstream &out, const fs::path &file) {
    out.flush();
    if (!out) throw sage_icp::io::KittiFormatError(file, "write failed");
}

/// The --output-dir files written as the run goes.
struct RunFiles {
    fs::path dir;
    std::ofstream kitti, tum, csv;

    explicit RunFiles(const fs::path &d) : dir(d) {
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec) throw sage_icp::io::KittiFormatError(dir, "cannot create: " + ec.message());
        kitti = openOutput(dir / "poses_kitti.txt");
        tum = openOutput(dir / "poses_tum.txt");
        csv = openOutput(dir / "frames.csv");
        csv << "frame,time,status,icp_iterations,correspondences,overlap,preprocess_ms,"
               "dynamic_removal_ms,downsample_ms,registration_ms,map_update_ms,total_ms\n";
        flushOutput(csv, dir / "frames.csv");
    }

    /// One frame: `pose` in the output frame, `time` [s].
    void write(std::size_t frame,
               double time,
               const Eigen::Isometry3d &pose,
               const sage_icp::FrameResult &r) {
        sage_icp::io::writeKittiPose(kitti, pose);
        // TUM: timestamp tx ty tz qx qy qz qw. The camera-frame pose of a KITTI sequence is only
        // float-orthonormal (Tr's general inverse); the quaternion of its closest rotation.
        const Eigen::Quaterniond q(Eigen::AngleAxisd(pose.rotation()));
        const Eigen::Vector3d t = pose.translation();
        char line[256];
        std::snprintf(line, sizeof(line), "%.6f %.9e %.9e %.9e %.9e %.9e %.9e %.9e\n", time, t.x(),
                      t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
        tum << line;
        const sage_icp::StageTimes &s = r.times;
        std::snprintf(line, sizeof(line), "%zu,%.6f,%s,%d,%zu,%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n",
                      frame, time, sage_icp::toString(r.status), r.registration.iterations,
                      r.registration.correspondences,
                      r.alignment.samples > 0 ? r.alignment.overlap : std::nan(""), s.preprocess,
                      s.dynamic_removal, s.downsample, s.registration, s.map_update, s.total());
        csv << line;
        flushOutput(kitti, dir / "poses_kitti.txt");
        flushOutput(tum, dir / "poses_tum.txt");
        flushOutput(csv, dir / "frames.csv");
    }
};

/// The settings a run uses: the preset's (`config`), then `file`'s, then the flags given.
template <class Config>
Config effectiveConfig(Config config, const Options &o, const sage_icp::tools::ConfigFile *file) {
    if (file != nullptr) sage_icp::tools::applyConfigFile(*file, o.config, config);
    for (const auto &[flag, setting] : o.flags) {
        try {
            sage_icp::applySetting(config, setting.first, setting.second);
        } catch (const sage_icp::SettingError &e) {
            throw std::invalid_argument(flag + ": " + e.what());
        }
    }
    return config;
}

/// The configuration the run uses: --config's, or the file's `configuration:` (they must agree).
std::string chooseConfiguration(const Options &o, const sage_icp::tools::ConfigFile *file) {
    if (file == nullptr || file->configuration.empty()) return o.config;
    const std::string &named = file->configuration;
    const auto configs = sage_icp::configurationNames();
    if (std::find(configs.begin(), configs.end(), named) == configs.end()) {
        std::string names;
        for (const auto &n : configs) names += (names.empty() ? "" : ", ") + n;
        throw sage_icp::tools::ConfigFileError(
            file->path, file->configuration_line,
            "unknown configuration '" + named + "' (configurations: " + names + ")");
    }
    if (o.config_given && named != o.config) {
        throw sage_icp::tools::ConfigFileError(
            file->path, file->configuration_line,
            "configuration '" + named + "' conflicts with --config " + o.config);
    }
    return named;
}

/// Absolute trajectory error: RMSE of the position differences, with no alignment (both
/// trajectories start at the first frame's pose, which odometry fixes), in metres.
double ateRmse(const std::vector<Eigen::Isometry3d> &gt, const std::vector<Eigen::Isometry3d> &r) {
    double sum = 0.0;
    for (std::size_t i = 0; i < gt.size(); ++i) {
        sum += (gt[i].translation() - r[i].translation()).squaredNorm();
    }
    return std::sqrt(sum / static_cast<double>(std::max<std::size_t>(1, gt.size())));
}

/// NaN as JSON null (nlohmann writes NaN as null too; said here so the intent is clear).
nlohmann::json number(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

/// The run's settings, read and checked before anything else: a bad file fails at once.
struct Settings {
    std::unique_ptr<sage_icp::tools::ConfigFile> file;  ///< --config-file, when given
    std::string yaml;                                   ///< the effective settings, as a file
    bool deskew = true;                                 ///< data.deskew
};

/// Reads --config-file, settles the configuration (into opt.config) and checks its settings.
Settings readSettings(Options &opt) {
    Settings s;
    if (!opt.config_file.empty()) {
        s.file = std::make_unique<sage_icp::tools::ConfigFile>(
            sage_icp::tools::readConfigFile(opt.config_file));
    }
    opt.config = chooseConfiguration(opt, s.file.get());
    sage_icp::visitConfiguration<sage_icp::io::KittiPoint>(
        opt.config, opt.preset, [&](auto &preset) {
            using Pipeline = std::decay_t<decltype(preset)>;
            const auto config = effectiveConfig(preset.config(), opt, s.file.get());
            try {
                const Pipeline check(config);  // the checks that involve several settings
            } catch (const std::invalid_argument &e) {
                if (!s.file) throw;
                throw sage_icp::tools::ConfigFileError(
                    s.file->path, 0, std::string("inconsistent settings: ") + e.what());
            }
            s.yaml = sage_icp::tools::configYaml(config, opt.config);
            s.deskew = config.pipeline.preprocess.deskew;
        });
    return s;
}

/// What the run reads: which frames, and where their labels and per-point times come from.
struct Input {
    sage_icp::io::ScanSequence seq;
    std::size_t first = 0;  ///< the first frame run
    std::size_t n = 0;      ///< frames run
    /// The first scan, read at once: whether the files carry labels and times is decided by it,
    /// and every other must then carry them too.
    sage_icp::io::LabelledScan first_scan;
    std::string labels;        ///< gt, none, DIR or onnx:MODEL_DIR (auto resolved)
    std::string label_dir;     ///< where .label files are read (labels/ for gt; none: empty)
    bool file_labels = false;  ///< from the scan files' label field
    bool file_times = false;   ///< from the scan files' t / time field
    bool deskew = false;       ///< per-point times are read (file fields or point_times/)
    bool camera = false;       ///< poses in camera 0's frame (calib.txt's Tr), else the LiDAR's

    Input(const Options &o, bool deskew_setting) : seq(o.sequence) {
        first = static_cast<std::size_t>(o.first);
        if (first >= seq.size()) {
            throw std::invalid_argument("--first " + std::to_string(first) + ": " + o.sequence +
                                        " has " + std::to_string(seq.size()) +
                                        " scans (frames 0.." + std::to_string(seq.size() - 1) +
                                        ")");
        }
        const std::size_t available = seq.size() - first;
        n = o.frames > 0 ? std::min<std::size_t>(static_cast<std::size_t>(o.frames), available)
                         : available;
        first_scan = seq.scan(first);
        labels = o.labels;
        if (labels == "auto") {
            labels = first_scan.has_labels || fs::is_directory(seq.directory() / "labels") ? "gt"
                                                                                           : "none";
        }
        file_labels = labels == "gt" && first_scan.has_labels;
        if (labels == "gt") {
            label_dir = "labels";
        } else if (labels != "none" && !segmented()) {
            label_dir = labelFolder(labels);
        }
        const bool read_times = o.deskew && deskew_setting;
        file_times = read_times && first_scan.has_times;
        deskew = file_times || (read_times && seq.hasPointTimes());
        camera = seq.hasCalib();
    }

    bool segmented() const { return labels.rfind("onnx:", 0) == 0; }
    /// --labels DIR: a folder of the sequence (labels_uniform_20, as the simulator writes them),
    /// else a path (absolute, or from the working directory).
    std::string labelFolder(const std::string &dir) const {
        if (fs::is_directory(seq.directory() / dir)) return dir;
        if (fs::is_directory(dir)) return fs::absolute(dir).string();
        throw std::invalid_argument("--labels " + dir + ": not a directory, neither in " +
                                    seq.directory().string() + " nor from here");
    }
    double frameTime(std::size_t frame) const {
        return seq.hasTimes() ? seq.times()[frame] : 0.1 * static_cast<double>(frame);
    }
    Eigen::Isometry3d outputFrame(const Eigen::Isometry3d &pose) const {
        return camera ? sage_icp::io::toCameraFrame({pose}, seq.Tr())[0] : pose;
    }
};

/// One frame as read: its points, and its labels and times when the run reads them.
struct Frame {
    sage_icp::io::LabelledScan file;
    std::vector<std::uint32_t> labels;  ///< empty when a segmenter labels the scan
    std::vector<double> times;
};

/// Reads frame `in.first + i` (the first one was read already).
Frame readFrame(Input &in, std::size_t i) {
    const std::size_t frame = in.first + i;
    Frame f;
    f.file = i == 0 ? std::move(in.first_scan) : in.seq.scan(frame);
    const std::size_t points = f.file.points.size();
    const auto require = [&](bool present, const char *what) {
        if (!present) {
            throw sage_icp::io::ScanFormatError(
                in.seq.scanPath(frame),
                std::string("no ") + what + " field, but the first scan has one");
        }
    };
    if (in.file_labels) {
        require(f.file.has_labels, "label");
        f.labels = std::move(f.file.labels);
    } else if (in.labels != "none" && !in.segmented()) {
        f.labels = in.seq.labels(frame, points, in.label_dir);
    }
    if (in.labels != "none" && !in.segmented() && f.labels.size() != points) {
        throw std::invalid_argument("frame " + std::to_string(frame) + ": " +
                                    std::to_string(f.labels.size()) + " labels for " +
                                    std::to_string(points) + " points");
    }
    if (in.file_times) {
        require(f.file.has_times, "t / time");
        f.times = std::move(f.file.times);
    } else if (in.deskew) {
        f.times = in.seq.pointTimes(frame, points);
    }
    return f;
}

/// What the run measured, frame by frame.
struct RunRecord {
    std::vector<Eigen::Isometry3d> poses;  ///< LiDAR frame, relative to the first frame run
    std::vector<double> ms;                ///< registration time, file reading excluded
    std::vector<double> segmentation_ms;
    std::vector<double> iterations, overlap, information;
    std::vector<sage_icp::StageTimes> stage_times;
    std::map<std::string, std::size_t> statuses;

    void add(const sage_icp::FrameResult &r, double frame_ms) {
        ms.push_back(frame_ms);
        poses.push_back(r.pose);
        iterations.push_back(r.registration.iterations);
        ++statuses[sage_icp::toString(r.status)];
        if (r.alignment.samples > 0) {
            overlap.push_back(r.alignment.overlap);
            information.push_back(r.alignment.information(0));
        }
        stage_times.push_back(r.times);
    }

    /// Mean (the paper's Table II) and median (the first frames, which build the map, weigh
    /// heavily in the mean of a short sequence) of one stage over all frames.
    std::pair<double, double> stage(double sage_icp::StageTimes::*member) const {
        std::vector<double> v;
        for (const auto &t : stage_times) v.push_back(t.*member);
        return {mean(v), percentile(v, 0.5)};
    }
};

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Writes the pipeline's final local map with its labels.
template <class Pipeline>
void saveMap(const Pipeline &pipeline, const std::string &file) {
    const sage_icp::LabelledCloud map = pipeline.map().points();
    sage_icp::io::LabelledScan cloud;
    cloud.has_labels = true;
    for (std::size_t k = 0; k < map.size(); ++k) {
        const Eigen::Vector3f p = map.points[k].cast<float>();
        cloud.points.push_back({p.x(), p.y(), p.z(), 0.0f});
        cloud.labels.push_back(map.labels[k]);
    }
    sage_icp::io::writePly(file, cloud);
}

/// Runs the pipeline over the input's frames, labelling each with `segmenter` when given.
template <class Pipeline>
void runFrames(Pipeline &pipeline,
               Input &in,
               sage_icp::Segmenter *segmenter,
               RunFiles *files,
               RunRecord &record) {
    std::optional<sage_icp::SegmentingPipeline<Pipeline>> segmenting;
    if (segmenter != nullptr) segmenting.emplace(*segmenter, pipeline);
    sage_icp::tools::Progress progress(in.n);
    for (std::size_t i = 0; i < in.n; ++i) {
        const Frame f = readFrame(in, i);
        const auto &scan = f.file.points;
        const double *times = in.deskew ? f.times.data() : nullptr;
        const auto t0 = std::chrono::steady_clock::now();
        const sage_icp::FrameResult r =
            segmenting
                ? segmenting->registerFrame(scan.data(), scan.size(), times)
                : pipeline.registerFrame(scan.data(), scan.size(),
                                         in.labels == "none" ? nullptr : f.labels.data(), times);
        double frame_ms = msSince(t0);
        if (segmenting) {
            record.segmentation_ms.push_back(segmenting->lastSegmentationMs());
            frame_ms -= segmenting->lastSegmentationMs();
        }
        record.add(r, frame_ms);
        if (files)
            files->write(in.first + i, in.frameTime(in.first + i), in.outputFrame(r.pose), r);
        progress.update(i + 1);
    }
}

/// The result against the sequence's ground truth (has_truth false without poses.txt).
struct Evaluation {
    bool has_truth = false;
    sage_icp::eval::MetricSummary summary;
    double final_error = 0.0;
    double ate = 0.0;
};

Evaluation evaluate(const Input &in, const std::vector<Eigen::Isometry3d> &result) {
    Evaluation e;
    if (!in.seq.hasPoses()) return e;
    e.has_truth = true;
    // The ground truth from frame `first`, re-based on it as the result is.
    const auto &all = in.seq.poses();
    const Eigen::Isometry3d origin_inv = all[in.first].inverse();
    std::vector<Eigen::Isometry3d> gt;
    for (std::size_t i = 0; i < in.n; ++i) gt.push_back(origin_inv * all[in.first + i]);
    if (!in.camera) gt = sage_icp::io::toLidarFrame(gt, Eigen::Isometry3d::Identity());
    e.summary = sage_icp::eval::summarize(sage_icp::eval::sequenceErrors(gt, result));
    e.final_error = sage_icp::eval::finalPositionError(gt, result);
    e.ate = ateRmse(gt, result);
    return e;
}

/// The summary on stdout; the last line is always frames=... (see the header).
void printSummary(const Options &opt,
                  const Input &in,
                  const RunRecord &record,
                  const Evaluation &e,
                  const std::string &segmenter_name) {
    const std::string poses_file =
        !opt.output.empty() ? opt.output : (fs::path(opt.output_dir) / "poses_kitti.txt").string();
    std::printf("config=%s labels=%s poses=%s frame=%s deskew=%s\n", opt.config.c_str(),
                in.labels.c_str(), poses_file.c_str(), in.camera ? "camera" : "lidar",
                in.file_times ? "scan_times"
                : in.deskew   ? "point_times"
                              : "off");
    const auto pre = record.stage(&sage_icp::StageTimes::preprocess);
    const auto rdi = record.stage(&sage_icp::StageTimes::dynamic_removal);
    const auto down = record.stage(&sage_icp::StageTimes::downsample);
    const auto reg = record.stage(&sage_icp::StageTimes::registration);
    const auto map = record.stage(&sage_icp::StageTimes::map_update);
    std::printf(
        "stages_mean_ms preprocess=%.3f dynamic_removal=%.3f downsample=%.3f registration=%.3f "
        "map_update=%.3f\n",
        pre.first, rdi.first, down.first, reg.first, map.first);
    std::printf(
        "stages_median_ms preprocess=%.3f dynamic_removal=%.3f downsample=%.3f "
        "registration=%.3f map_update=%.3f\n",
        pre.second, rdi.second, down.second, reg.second, map.second);
    const auto &iterations = record.iterations;
    std::printf("icp_iterations mean=%.2f median=%.0f p95=%.0f max=%.0f\n", mean(iterations),
                percentile(iterations, 0.5), percentile(iterations, 0.95),
                percentile(iterations, 1.0));
    std::printf("status");
    for (const auto &[name, count] : record.statuses) std::printf(" %s=%zu", name.c_str(), count);
    std::printf("\n");
    if (!record.overlap.empty()) {
        std::printf(
            "alignment overlap_min=%.3f overlap_median=%.3f information_min=%.4f "
            "information_median=%.4f\n",
            percentile(record.overlap, 0.0), percentile(record.overlap, 0.5),
            percentile(record.information, 0.0), percentile(record.information, 0.5));
    }
    if (e.has_truth) {
        if (e.summary.segments > 0) {
            std::printf(
                "kitti_translation_error_percent=%.6f kitti_rotation_error_deg_per_100m=%.6f "
                "segments=%zu\n",
                e.summary.translation_error_percent, e.summary.rotation_error_deg_per_100m,
                e.summary.segments);
        } else {
            std::printf("kitti_metric=none (the ground truth path is shorter than 100 m)\n");
        }
        std::printf("final_position_error_m=%.4f\n", e.final_error);
    }
    if (!record.segmentation_ms.empty()) {
        std::printf("segmentation_ms mean=%.3f median=%.3f (%s)\n", mean(record.segmentation_ms),
                    percentile(record.segmentation_ms, 0.5), segmenter_name.c_str());
    }
    const auto &ms = record.ms;
    std::printf("frames=%zu mean_ms=%.3f median_ms=%.3f p95_ms=%.3f\n", ms.size(), mean(ms),
                percentile(ms, 0.5), percentile(ms, 0.95));
}

/// --output-dir's metrics.json.
nlohmann::json metricsJson(const Options &opt,
                           const Input &in,
                           const RunRecord &record,
                           const Evaluation &e) {
    nlohmann::json metrics;
    metrics["input"] = opt.sequence;
    metrics["config"] = opt.config;
    metrics["labels"] = in.labels;
    metrics["first_frame"] = in.first;
    metrics["frames"] = in.n;
    metrics["pose_frame"] = in.camera ? "camera" : "lidar";
    metrics["ground_truth"] = e.has_truth;
    if (e.has_truth) {
        const bool segments = e.summary.segments > 0;
        metrics["kitti_translation_error_percent"] =
            segments ? number(e.summary.translation_error_percent) : nlohmann::json();
        metrics["kitti_rotation_error_deg_per_100m"] =
            segments ? number(e.summary.rotation_error_deg_per_100m) : nlohmann::json();
        metrics["kitti_segments"] = e.summary.segments;
        metrics["ate_rmse_m"] = number(e.ate);
        metrics["ate_alignment"] = "none (both trajectories start at the first frame's pose)";
        metrics["final_position_error_m"] = number(e.final_error);
    }
    const auto &ms = record.ms;
    metrics["timing_ms"] = {
        {"mean", number(mean(ms))},
        {"median", number(percentile(ms, 0.5))},
        {"p95", number(percentile(ms, 0.95))},
        {"stages_mean",
         {{"preprocess", number(record.stage(&sage_icp::StageTimes::preprocess).first)},
          {"dynamic_removal", number(record.stage(&sage_icp::StageTimes::dynamic_removal).first)},
          {"downsample", number(record.stage(&sage_icp::StageTimes::downsample).first)},
          {"registration", number(record.stage(&sage_icp::StageTimes::registration).first)},
          {"map_update", number(record.stage(&sage_icp::StageTimes::map_update).first)}}}};
    if (!record.segmentation_ms.empty()) {
        metrics["timing_ms"]["segmentation_mean"] = number(mean(record.segmentation_ms));
    }
    metrics["status"] = record.statuses;
    return metrics;
}

std::unique_ptr<sage_icp::Segmenter> loadSegmenter(const Input &in) {
    if (!in.segmented()) return nullptr;
#ifdef SAGE_ICP_HAVE_ONNX_SEGMENTER
    return sage_icp::onnx::loadOnnxSegmenter(in.labels.substr(5));
#else
    throw std::invalid_argument("--labels onnx:DIR needs the OpenCV segmenter example (not built)");
#endif
}

/// Creates --output-dir with its config.yaml, and checks the other outputs writable: every output
/// is opened before the first frame, so an unwritable path is found now.
std::unique_ptr<RunFiles> openOutputs(const Options &opt, const Settings &settings) {
    std::unique_ptr<RunFiles> files;
    if (!opt.output_dir.empty()) {
        files = std::make_unique<RunFiles>(opt.output_dir);
        const fs::path yaml_file = files->dir / "config.yaml";
        std::ofstream yaml = openOutput(yaml_file);
        yaml << "# the effective settings of this sage_icp_kitti run (a --config-file)\n"
             << settings.yaml;
        flushOutput(yaml, yaml_file);
    }
    if (!opt.output.empty()) checkWritable(opt.output);
    if (!opt.save_map.empty()) checkWritable(opt.save_map);
    return files;
}

void warnUnlabelled(const Options &opt) {
    std::fprintf(stderr,
                 "sage_icp_kitti: warning: '%s' is a semantic configuration but %s has no labels "
                 "(no label field, no labels/ folder, or --labels none): every point is "
                 "unlabelled\n",
                 opt.config.c_str(), opt.sequence.c_str());
}

int run(Options opt) {
    const Settings settings = readSettings(opt);
    if (!opt.dump_config.empty()) {
        std::printf("# sage_icp_kitti %s: configuration '%s' (read back with --config-file)\n%s",
                    SAGE_ICP_VERSION, opt.config.c_str(), settings.yaml.c_str());
        return 0;
    }
    if (opt.output_dir.empty() && settings.file) opt.output_dir = settings.file->out_dir;
    if (opt.output.empty() && opt.output_dir.empty()) {
        throw std::invalid_argument("give --output POSES.txt or --output-dir DIR (or out_dir: in " +
                                    opt.config_file + ")");
    }
    Input in(opt, settings.deskew);
    const std::unique_ptr<RunFiles> files = openOutputs(opt, settings);
    const std::unique_ptr<sage_icp::Segmenter> segmenter = loadSegmenter(in);
    RunRecord record;
    sage_icp::visitConfiguration<sage_icp::io::KittiPoint>(
        opt.config, opt.preset, [&](auto &preset) {
            using Pipeline = std::decay_t<decltype(preset)>;
            Pipeline pipeline(effectiveConfig(preset.config(), opt, settings.file.get()));
            if (UsesLabels<Pipeline>::value && in.labels == "none") warnUnlabelled(opt);
            if (opt.initial_motion != 0.0) {
                pipeline.setMotionPrior(
                    Eigen::Isometry3d(Eigen::Translation3d(opt.initial_motion, 0.0, 0.0)));
            }
            runFrames(pipeline, in, segmenter.get(), files.get(), record);
            if (!opt.save_map.empty()) saveMap(pipeline, opt.save_map);
        });
    const auto result =
        in.camera ? sage_icp::io::toCameraFrame(record.poses, in.seq.Tr()) : record.poses;
    if (!opt.output.empty()) sage_icp::io::writeKittiPoses(opt.output, result);
    const Evaluation e = evaluate(in, result);
    printSummary(opt, in, record, e, segmenter ? segmenter->name() : "");
    if (files) {
        const fs::path json_file = files->dir / "metrics.json";
        std::ofstream json = openOutput(json_file);
        json << metricsJson(opt, in, record, e).dump(2) << "\n";
        flushOutput(json, json_file);
    }
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    const Options opt = parse(argc, argv);
    try {
        return run(opt);
    } catch (const std::invalid_argument &e) {
        std::fprintf(stderr, "sage_icp_kitti: %s\n", e.what());
        return 2;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "sage_icp_kitti: %s\n", e.what());
        return 1;
    }
}

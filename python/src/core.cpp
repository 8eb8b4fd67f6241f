// sage_icp._core: the pybind11 module under the `sage_icp` Python package (python/sage_icp/).
//
// Points are read in place when the array is a C-contiguous (N, 3) or (N, 4) float32 / float64
// array (each layout has its own pipeline instantiation, erased_pipeline.hpp); other strides are
// copied to a contiguous array first (FrameResult.input_copied says which happened). A Pipeline's
// point layout is fixed by its first frame, as a C++ pipeline's PointT is. The GIL is released
// while a frame registers; a mutex keeps concurrent calls on one Pipeline in order.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "erased_pipeline.hpp"
#include "sage_icp/eval/kitti_metric.hpp"
#include "sage_icp/io/kitti.hpp"
#include "sage_icp/io/kitti_sequence.hpp"

namespace py = pybind11;

namespace sage_icp::python {
namespace {

using Trajectory = std::vector<Eigen::Isometry3d>;

std::string shapeOf(const py::array &a) {
    std::string s = "(";
    for (py::ssize_t k = 0; k < a.ndim(); ++k) {
        s += (k ? ", " : "") + std::to_string(a.shape(k));
    }
    return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string dtypeOf(const py::array &a) {
    return py::str(a.dtype()).cast<std::string>();
}

/// A std::vector moved into a NumPy array that owns it (no copy).
template <class T>
py::array_t<T> ownedArray(std::vector<T> &&v, std::vector<py::ssize_t> shape) {
    auto *heap = new std::vector<T>(std::move(v));
    py::capsule owner(heap, [](void *p) { delete static_cast<std::vector<T> *>(p); });
    return py::array_t<T>(shape, heap->data(), owner);
}

py::array_t<double> posesArray(const Trajectory &poses) {
    py::array_t<double> out(
        {static_cast<py::ssize_t>(poses.size()), py::ssize_t{4}, py::ssize_t{4}});
    auto v = out.mutable_unchecked<3>();
    for (std::size_t i = 0; i < poses.size(); ++i) {
        for (int r = 0; r < 4; ++r) {
            for (int c = 0; c < 4; ++c) v(i, r, c) = poses[i].matrix()(r, c);
        }
    }
    return out;
}

Eigen::Matrix4d matrixOf(const Eigen::Isometry3d &T) {
    return T.matrix();
}

/// (N, 4, 4), (N, 3, 4) or (N, 12) array_like of poses, or a KITTI pose file (str / PathLike).
Trajectory trajectoryOf(const py::object &obj, const char *what) {
    if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
        return io::readKittiPoses(obj.cast<std::filesystem::path>());
    }
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
    if (!a) throw py::type_error(std::string(what) + ": expected an array of poses or a path");
    const bool ok = (a.ndim() == 3 && (a.shape(1) == 4 || a.shape(1) == 3) && a.shape(2) == 4) ||
                    (a.ndim() == 2 && a.shape(1) == 12);
    if (!ok) {
        throw py::value_error(std::string(what) +
                              ": expected poses of shape (N, 4, 4), (N, 3, 4) or (N, 12), got " +
                              shapeOf(a));
    }
    const std::size_t n = static_cast<std::size_t>(a.shape(0));
    const int rows = a.ndim() == 3 ? static_cast<int>(a.shape(1)) : 3;
    const double *d = a.data();
    Trajectory out(n, Eigen::Isometry3d::Identity());
    for (std::size_t i = 0; i < n; ++i) {
        for (int r = 0; r < rows; ++r) {
            for (int c = 0; c < 4; ++c) out[i].matrix()(r, c) = d[(i * rows + r) * 4 + c];
        }
    }
    return out;
}

Eigen::Isometry3d transformOf(const Eigen::Matrix4d &m) {
    Eigen::Isometry3d T;
    T.matrix() = m;
    return T;
}

/// The type name of a Python value, for messages.
std::string typeName(const py::handle &v) {
    return py::str(py::type::of(v).attr("__name__")).cast<std::string>();
}

/// A Python value as a SettingValue (bool, int and float, NumPy scalars included; a str for a
/// key that takes a name, a sequence of ints for one that takes a list, SettingInfo::kind).
SettingValue settingValueOf(const std::string &key, const py::handle &v) {
    const py::module_ np = py::module_::import("numpy");  // not static: outlives the interpreter
    const SettingInfo *info = findSetting(key);
    const SettingKind kind = info != nullptr ? info->kind : SettingKind::kScalar;
    const auto isBool = [&](const py::handle &x) {
        return PyBool_Check(x.ptr()) || py::isinstance(x, np.attr("bool_"));
    };
    const auto isInteger = [&](const py::handle &x) {
        return !isBool(x) && (PyLong_Check(x.ptr()) || py::isinstance(x, np.attr("integer")));
    };
    const bool text = py::isinstance<py::str>(v);
    if (kind == SettingKind::kName && text) return v.cast<std::string>();
    if (kind == SettingKind::kIntegerList && !text && py::isinstance<py::sequence>(v)) {
        std::vector<long long> out;
        for (const py::handle &x : v) {
            const std::string element = "element " + std::to_string(out.size());
            if (!isInteger(x)) {
                throw SettingError(key, element + " must be an integer, got " + typeName(x));
            }
            try {
                out.push_back(x.cast<long long>());
            } catch (const py::cast_error &) {
                throw SettingError(key, element + ": integer out of range");
            }
        }
        return out;
    }
    if (kind == SettingKind::kIntegerList) {
        throw SettingError(key, "must be a list of integers, got " + typeName(v));
    }
    if (isBool(v)) return v.cast<bool>();
    if (isInteger(v)) {
        try {
            return v.cast<long long>();
        } catch (const py::cast_error &) {
            throw SettingError(key, "integer out of range");
        }
    }
    if (PyFloat_Check(v.ptr()) || py::isinstance(v, np.attr("floating"))) return v.cast<double>();
    if (kind == SettingKind::kName) {
        throw SettingError(key, "must be a name (a str), got " + typeName(v));
    }
    throw SettingError(key, "must be a number or a bool, got " + typeName(v));
}

/// Full key for `name`: a full key as is, a short name (the part after the last '.') resolved.
/// KISS-ICP's keys come first in the table and win a shared short name (voxel_size is
/// mapping.voxel_size); any other short name must name one key (spacing is in two sections).
std::string fullKey(const std::string &name) {
    std::vector<std::string> matches;
    for (const SettingInfo &info : settingKeys()) {
        const std::string key = info.key;
        if (name == key) return key;
        if (name == key.substr(key.rfind('.') + 1)) matches.push_back(key);
    }
    if (matches.empty()) return name;  // unknown: applySetting names it and lists the known keys
    const std::string first = matches.front();
    const bool kiss = first.rfind("data.", 0) == 0 || first.rfind("mapping.", 0) == 0 ||
                      first.rfind("adaptive_threshold.", 0) == 0 ||
                      first.rfind("registration.", 0) == 0;
    if (matches.size() > 1 && !kiss) {
        std::string all;
        for (const auto &m : matches) all += (all.empty() ? "" : ", ") + m;
        throw SettingError(name, "ambiguous short name (" + all + "): give the full key");
    }
    return first;
}

Settings settingsOf(const py::object &settings, const py::kwargs &kwargs) {
    Settings out;
    const auto add = [&](const std::string &name, const py::handle &value) {
        const std::string key = fullKey(name);
        for (const auto &kv : out) {
            if (kv.first == key) throw SettingError(key, "given twice");
        }
        out.emplace_back(key, settingValueOf(key, value));
    };
    if (!settings.is_none()) {
        if (!py::isinstance<py::dict>(settings)) {
            throw py::type_error("Pipeline: settings must be a dict of {key: value}");
        }
        for (const auto &kv : settings.cast<py::dict>()) add(py::str(kv.first), kv.second);
    }
    for (const auto &kv : kwargs) add(py::str(kv.first), kv.second);
    return out;
}

struct PyFrameResult {
    FrameResult result;
    bool input_copied = false;
};

class PyPipeline {
  public:
    PyPipeline(std::string config, Settings settings)
        : config_(std::move(config)),
          settings_(std::move(settings)),
          // Built now so that a bad name or setting fails here; replaced when the first frame
          // has another layout.
          pipeline_(makePipeline(Layout::kFloat32x4, config_, settings_)) {}

    PyFrameResult registerFrame(const py::object &points_in,
                                const py::object &labels_in,
                                const py::object &times_in) {
        py::array points = py::array::ensure(points_in);
        if (!points) throw py::type_error("register_frame: points must be an array_like");
        const char kind = points.dtype().kind();
        const py::ssize_t item = points.dtype().itemsize();
        if (kind != 'f' || (item != 4 && item != 8)) {
            throw py::type_error("register_frame: points must be float32 or float64, got dtype " +
                                 dtypeOf(points));
        }
        if (points.ndim() != 2 || (points.shape(1) != 3 && points.shape(1) != 4)) {
            throw py::value_error(
                "register_frame: points must have shape (N, 3) or (N, 4), got shape " +
                shapeOf(points));
        }
        const bool wide = points.shape(1) == 4;
        const Layout layout = item == 4 ? (wide ? Layout::kFloat32x4 : Layout::kFloat32x3)
                                        : (wide ? Layout::kFloat64x4 : Layout::kFloat64x3);
        const void *before = points.data();
        if (item == 4) {
            points = py::array_t<float, py::array::c_style>::ensure(points);
        } else {
            points = py::array_t<double, py::array::c_style>::ensure(points);
        }
        const bool copied = points.data() != before;
        const std::size_t n = static_cast<std::size_t>(points.shape(0));

        py::array_t<std::uint32_t, py::array::c_style> labels;
        std::vector<std::uint32_t> converted_labels;
        const std::uint32_t *label_ptr = nullptr;
        if (!labels_in.is_none()) {
            label_ptr = labelsOf(labels_in, n, labels, converted_labels);
        }
        py::array_t<double, py::array::c_style> times;
        const double *time_ptr = nullptr;
        if (!times_in.is_none()) time_ptr = timesOf(times_in, n, times);

        PyFrameResult out;
        out.input_copied = copied;
        {
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(mutex_);
            if (!layout_) {
                if (layout != Layout::kFloat32x4) {
                    pipeline_ = makePipeline(layout, config_, settings_);
                    if (motion_prior_) pipeline_->setMotionPrior(*motion_prior_);
                }
                layout_ = layout;
            } else if (*layout_ != layout) {
                throw std::invalid_argument(
                    std::string("register_frame: this pipeline reads ") + toString(*layout_) +
                    " points (fixed by its first frame), got " + toString(layout) +
                    "; convert the array or call reset()");
            }
            out.result = pipeline_->registerFrame(points.data(), n, label_ptr, time_ptr);
            poses_.push_back(out.result.pose);
        }
        return out;
    }

    py::tuple localMap() const {
        LabelledCloud map;
        {
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(mutex_);
            map = pipeline_->localMap();
        }
        py::array_t<double> points({static_cast<py::ssize_t>(map.size()), py::ssize_t{3}});
        auto p = points.mutable_unchecked<2>();
        for (std::size_t i = 0; i < map.size(); ++i) {
            for (int k = 0; k < 3; ++k) p(i, k) = map.points[i](k);
        }
        return py::make_tuple(
            points, ownedArray(std::move(map.labels), {static_cast<py::ssize_t>(map.size())}));
    }

    void reset() {
        auto fresh = makePipeline(Layout::kFloat32x4, config_, settings_);
        std::lock_guard<std::mutex> lock(mutex_);
        pipeline_ = std::move(fresh);
        layout_.reset();
        motion_prior_.reset();
        poses_.clear();
    }

    /// SageICP::setMotionPrior; `delta` must be a rigid 4x4 transform.
    void setMotionPrior(const Eigen::Matrix4d &delta) {
        const Eigen::Matrix3d R = delta.topLeftCorner<3, 3>();
        const bool rigid = delta.allFinite() &&
                           delta.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)) &&
                           (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
                           R.determinant() > 0.0;
        if (!rigid) {
            throw py::value_error(
                "set_motion_prior: delta must be a rigid 4x4 transform (rotation and translation, "
                "last row 0 0 0 1)");
        }
        std::lock_guard<std::mutex> lock(mutex_);
        pipeline_->setMotionPrior(transformOf(delta));
        // Before the first frame the pipeline may still be replaced for another point layout.
        if (!layout_) motion_prior_ = transformOf(delta);
    }

    py::array_t<double> poses() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return posesArray(poses_);
    }

    Eigen::Matrix4d lastPose() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return poses_.empty() ? Eigen::Matrix4d::Identity() : poses_.back().matrix();
    }

    py::dict settings() const {
        Settings s;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            s = pipeline_->settings();
        }
        py::dict d;
        for (const auto &[key, value] : s) {
            std::visit([&](auto v) { d[py::str(key)] = v; }, value);
        }
        return d;
    }

    const std::string &config() const { return config_; }
    py::object layout() const {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!layout_) return py::none();
        return py::str(toString(*layout_));
    }
    std::size_t size() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return poses_.size();
    }

  private:
    static const std::uint32_t *labelsOf(const py::object &in,
                                         std::size_t n,
                                         py::array_t<std::uint32_t, py::array::c_style> &keep,
                                         std::vector<std::uint32_t> &converted) {
        py::array a = py::array::ensure(in);
        if (!a) throw py::type_error("register_frame: labels must be an array_like");
        const char kind = a.dtype().kind();
        if (kind != 'u' && kind != 'i') {
            throw py::type_error("register_frame: labels must be an integer array, got dtype " +
                                 dtypeOf(a));
        }
        if (a.ndim() != 1) {
            throw py::value_error("register_frame: labels must have shape (N,), got shape " +
                                  shapeOf(a));
        }
        if (static_cast<std::size_t>(a.shape(0)) != n) {  // the C++ API's message
            throw py::value_error("SageICP::registerFrame: " + std::to_string(a.shape(0)) +
                                  " labels for " + std::to_string(n) + " points");
        }
        if (kind == 'u' && a.dtype().itemsize() == 4) {
            keep = py::array_t<std::uint32_t, py::array::c_style>::ensure(a);
            return keep.data();
        }
        // Other integer types: converted, each value checked to be a uint32 label word.
        const auto wide =
            py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(a);
        if (kind == 'u' && a.dtype().itemsize() == 8) {
            const auto u =
                py::array_t<unsigned long long, py::array::c_style | py::array::forcecast>::ensure(
                    a);
            converted.resize(n);
            for (std::size_t i = 0; i < n; ++i) {
                if (u.data()[i] > std::numeric_limits<std::uint32_t>::max()) {
                    throw py::value_error("register_frame: labels[" + std::to_string(i) + "] = " +
                                          std::to_string(u.data()[i]) + " is not a uint32 label");
                }
                converted[i] = static_cast<std::uint32_t>(u.data()[i]);
            }
            return converted.data();
        }
        converted.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const long long v = wide.data()[i];
            if (v < 0 || v > static_cast<long long>(std::numeric_limits<std::uint32_t>::max())) {
                throw py::value_error("register_frame: labels[" + std::to_string(i) +
                                      "] = " + std::to_string(v) + " is not a uint32 label");
            }
            converted[i] = static_cast<std::uint32_t>(v);
        }
        return converted.data();
    }

    static const double *timesOf(const py::object &in,
                                 std::size_t n,
                                 py::array_t<double, py::array::c_style> &keep) {
        py::array a = py::array::ensure(in);
        if (!a) throw py::type_error("register_frame: times must be an array_like");
        if (a.dtype().kind() != 'f') {
            throw py::type_error("register_frame: times must be a float array, got dtype " +
                                 dtypeOf(a));
        }
        if (a.ndim() != 1) {
            throw py::value_error("register_frame: times must have shape (N,), got shape " +
                                  shapeOf(a));
        }
        if (static_cast<std::size_t>(a.shape(0)) != n) {
            throw py::value_error("register_frame: " + std::to_string(a.shape(0)) + " times for " +
                                  std::to_string(n) + " points");
        }
        keep = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
        return keep.data();
    }

    std::string config_;
    Settings settings_;
    std::unique_ptr<ErasedPipeline> pipeline_;
    std::optional<Layout> layout_;
    std::optional<Eigen::Isometry3d> motion_prior_;  ///< set before the first frame
    Trajectory poses_;
    mutable std::mutex mutex_;
};

template <class T>
std::string fieldsRepr(const char *name, const T &fields) {
    std::string s = std::string(name) + "(";
    bool first = true;
    for (const auto &[key, value] : fields) {
        s += (first ? "" : ", ") + key + "=" + value;
        first = false;
    }
    return s + ")";
}

std::string num(double v) {
    return py::str(py::float_(v)).cast<std::string>();
}

void bindResults(py::module_ &m) {
    py::class_<StageTimes>(m, "StageTimes", "Wall-clock time of each stage of one frame [ms].")
        .def_readonly("preprocess", &StageTimes::preprocess)
        .def_readonly("dynamic_removal", &StageTimes::dynamic_removal)
        .def_readonly("downsample", &StageTimes::downsample)
        .def_readonly("registration", &StageTimes::registration)
        .def_readonly("map_update", &StageTimes::map_update)
        .def_property_readonly("total", &StageTimes::total)
        .def("__repr__", [](const StageTimes &t) {
            return fieldsRepr("StageTimes", std::vector<std::pair<std::string, std::string>>{
                                                {"preprocess", num(t.preprocess)},
                                                {"dynamic_removal", num(t.dynamic_removal)},
                                                {"downsample", num(t.downsample)},
                                                {"registration", num(t.registration)},
                                                {"map_update", num(t.map_update)}});
        });

    py::class_<PreprocessStats>(m, "PreprocessStats", "How many points each step removed.")
        .def_readonly("input", &PreprocessStats::input)
        .def_readonly("non_finite", &PreprocessStats::non_finite)
        .def_readonly("out_of_range", &PreprocessStats::out_of_range)
        .def_readonly("label_dropped", &PreprocessStats::label_dropped)
        .def_readonly("kept", &PreprocessStats::kept)
        .def_readonly("label_voted", &PreprocessStats::label_voted)
        .def_readonly("deskewed", &PreprocessStats::deskewed)
        .def("__repr__", [](const PreprocessStats &s) {
            return "PreprocessStats(input=" + std::to_string(s.input) +
                   ", non_finite=" + std::to_string(s.non_finite) +
                   ", out_of_range=" + std::to_string(s.out_of_range) +
                   ", label_dropped=" + std::to_string(s.label_dropped) +
                   ", kept=" + std::to_string(s.kept) +
                   ", label_voted=" + std::to_string(s.label_voted) +
                   ", deskewed=" + (s.deskewed ? "True" : "False") + ")";
        });

    py::class_<RegistrationResult>(m, "RegistrationResult")
        .def_readonly("iterations", &RegistrationResult::iterations)
        .def_readonly("correspondences", &RegistrationResult::correspondences)
        .def_readonly("converged", &RegistrationResult::converged)
        .def_property_readonly("hessian", [](const RegistrationResult &r) { return r.hessian; })
        .def("__repr__", [](const RegistrationResult &r) {
            return "RegistrationResult(iterations=" + std::to_string(r.iterations) +
                   ", correspondences=" + std::to_string(r.correspondences) +
                   ", converged=" + (r.converged ? "True" : "False") + ")";
        });

    py::class_<AlignmentReport>(m, "AlignmentReport",
                                "Degeneracy and overlap of one registration (alignment_check.hpp).")
        .def_readonly("evaluated", &AlignmentReport::evaluated)
        .def_readonly("samples", &AlignmentReport::samples)
        .def_readonly("overlap", &AlignmentReport::overlap)
        .def_property_readonly("information",
                               [](const AlignmentReport &a) { return Vector6d(a.information); })
        .def_property_readonly(
            "directions",
            [](const AlignmentReport &a) { return Eigen::Matrix<double, 6, 6>(a.directions); })
        .def_readonly("characteristic_range", &AlignmentReport::characteristic_range)
        .def_readonly("degenerate_directions", &AlignmentReport::degenerate_directions)
        .def_property_readonly("degenerate", &AlignmentReport::degenerate)
        .def("__repr__", [](const AlignmentReport &a) {
            return "AlignmentReport(evaluated=" + std::string(a.evaluated ? "True" : "False") +
                   ", samples=" + std::to_string(a.samples) + ", overlap=" + num(a.overlap) +
                   ", min_information=" + num(a.information(0)) +
                   ", degenerate_directions=" + std::to_string(a.degenerate_directions) + ")";
        });

    py::class_<DynamicRemovalResult>(m, "DynamicRemovalResult", "RDI's decisions for one frame.")
        .def_readonly("vehicle_points", &DynamicRemovalResult::vehicle_points)
        .def_readonly("small_cluster_points", &DynamicRemovalResult::small_cluster_points)
        .def_readonly("removed_points", &DynamicRemovalResult::removed_points)
        .def_property_readonly("num_instances",
                               [](const DynamicRemovalResult &d) { return d.instances.size(); })
        .def_property_readonly("removed", [](const DynamicRemovalResult &d) {
            py::array_t<bool> out(static_cast<py::ssize_t>(d.removed.size()));
            auto v = out.mutable_unchecked<1>();
            for (std::size_t i = 0; i < d.removed.size(); ++i) v(i) = d.removed[i];
            return out;
        });

    py::class_<PyFrameResult>(m, "FrameResult", "What register_frame returns.")
        .def_property_readonly(
            "pose", [](const PyFrameResult &r) { return matrixOf(r.result.pose); },
            "4x4 sensor pose in the first frame")
        .def_property_readonly(
            "status", [](const PyFrameResult &r) { return std::string(toString(r.result.status)); },
            "ok, first_frame, no_valid_points, not_converged, no_correspondences, degenerate or "
            "low_overlap")
        .def_property_readonly("times", [](const PyFrameResult &r) { return r.result.times; })
        .def_property_readonly("preprocess",
                               [](const PyFrameResult &r) { return r.result.preprocess; })
        .def_property_readonly("registration",
                               [](const PyFrameResult &r) { return r.result.registration; })
        .def_property_readonly("alignment",
                               [](const PyFrameResult &r) { return r.result.alignment; })
        .def_property_readonly("dynamic", [](const PyFrameResult &r) { return r.result.dynamic; })
        .def_property_readonly("num_frame_points",
                               [](const PyFrameResult &r) { return r.result.num_frame_points; })
        .def_property_readonly("num_source_points",
                               [](const PyFrameResult &r) { return r.result.num_source_points; })
        .def_property_readonly("sigma", [](const PyFrameResult &r) { return r.result.sigma; })
        .def_readonly("input_copied", &PyFrameResult::input_copied,
                      "True when the points had to be copied to a C-contiguous array first")
        .def("__repr__", [](const PyFrameResult &r) {
            const Eigen::Vector3d t = r.result.pose.translation();
            return "FrameResult(status='" + std::string(toString(r.result.status)) +
                   "', translation=[" + num(t.x()) + ", " + num(t.y()) + ", " + num(t.z()) +
                   "], total_ms=" + num(r.result.times.total()) + ")";
        });
}

void bindPipeline(py::module_ &m) {
    py::class_<PyPipeline>(m, "Pipeline", R"doc(
Pipeline(config="sage", settings=None, **kwargs)

A LiDAR odometry pipeline. `config` is a preset name (sage_icp.configurations()). Settings are the
KISS-ICP configuration keys (sage_icp.setting_keys()), either in `settings` by full key
({"data.max_range": 80.0}) or as keyword arguments by the part after the last dot
(max_range=80.0); both forms may also be mixed. Enumerations take a name (kernel="sigma_third")
and lists of label ids a list of ints (classes=[40, 48]). Unknown keys and bad values raise
sage_icp.SettingError (a ValueError) naming the key.)doc")
        .def(py::init([](const std::string &config, const py::object &settings,
                         const py::kwargs &kwargs) {
                 return std::make_unique<PyPipeline>(config, settingsOf(settings, kwargs));
             }),
             py::arg("config") = "sage", py::arg("settings") = py::none())
        .def("register_frame", &PyPipeline::registerFrame, py::arg("points"),
             py::arg("labels") = py::none(), py::arg("times") = py::none(),
             R"doc(Registers one scan: points (N, 3) or (N, 4) float32/float64 (a 4th column is
ignored), labels (N,) SemanticKITTI uint32 words, times (N,) per-point times. Returns a FrameResult.)doc")
        .def("local_map", &PyPipeline::localMap,
             "(points (M, 3) float64, labels (M,) uint16 class ids) of the local map")
        .def("reset", &PyPipeline::reset,
             "Empties the map and the trajectory (same settings, no motion prior).")
        .def("set_motion_prior", &PyPipeline::setMotionPrior, py::arg("delta"),
             R"doc(Replaces the constant-velocity model's motion for the next frame (its prediction
and its deskewing) with `delta`, the (4, 4) rigid motion from the last registered frame to the next
one, e.g. from wheel odometry or the vehicle's speed (SageICP::setMotionPrior). Before the first
frame it is the motion assumed for the first two; the first scan still defines the origin.
Raises ValueError for a matrix that is not a rigid transform.)doc")
        .def_property_readonly("poses", &PyPipeline::poses, "(F, 4, 4) poses of every frame so far")
        .def_property_readonly("last_pose", &PyPipeline::lastPose)
        .def_property_readonly("config", &PyPipeline::config)
        .def_property_readonly("settings", &PyPipeline::settings,
                               "the value of every setting key this configuration has")
        .def_property_readonly("layout", &PyPipeline::layout,
                               "the point layout fixed by the first frame (None before it)")
        .def("__len__", &PyPipeline::size)
        .def("__repr__", [](const PyPipeline &p) {
            return "Pipeline(config='" + p.config() + "', frames=" + std::to_string(p.size()) + ")";
        });

    m.def("configurations", &configurationNames, "every preset name Pipeline accepts");
    m.def(
        "setting_keys",
        [] {
            py::dict d;
            for (const SettingInfo &info : settingKeys()) d[info.key] = info.description;
            return d;
        },
        "{key: description} of every setting");
}

void bindIo(py::module_ &m) {
    using std::filesystem::path;
    m.def(
        "read_kitti_scan",
        [](const path &file) {
            std::vector<io::KittiPoint> scan = io::readKittiScan(file);
            const auto n = static_cast<py::ssize_t>(scan.size());
            std::vector<float> flat(reinterpret_cast<const float *>(scan.data()),
                                    reinterpret_cast<const float *>(scan.data()) + 4 * n);
            return ownedArray(std::move(flat), {n, 4});
        },
        py::arg("path"), "A Velodyne .bin scan as an (N, 4) float32 array (x, y, z, reflectance)");
    m.def(
        "read_labels",
        [](const path &file, std::optional<std::size_t> num_points) {
            auto labels = num_points ? io::readSemanticKittiLabels(file, *num_points)
                                     : io::readSemanticKittiLabels(file);
            const auto n = static_cast<py::ssize_t>(labels.size());
            return ownedArray(std::move(labels), {n});
        },
        py::arg("path"), py::arg("num_points") = py::none(),
        "A SemanticKITTI .label file as an (N,) uint32 array (checked against num_points)");
    m.def(
        "read_poses", [](const path &file) { return posesArray(io::readKittiPoses(file)); },
        py::arg("path"), "A KITTI poses file as an (N, 4, 4) float64 array");
    m.def(
        "write_poses",
        [](const path &file, const py::object &poses) {
            io::writeKittiPoses(file, trajectoryOf(poses, "write_poses"));
        },
        py::arg("path"), py::arg("poses"), "Writes poses in the KITTI format (%.9e), as the tools");
    m.def(
        "read_calib", [](const path &file) { return matrixOf(io::readKittiCalibTr(file)); },
        py::arg("path"), "The Tr (LiDAR -> camera 0) of a calib.txt as a 4x4 array");
    m.def(
        "read_times",
        [](const path &file) {
            auto t = io::readKittiTimes(file);
            const auto n = static_cast<py::ssize_t>(t.size());
            return ownedArray(std::move(t), {n});
        },
        py::arg("path"));
    m.def(
        "to_camera_frame",
        [](const py::object &poses, const Eigen::Matrix4d &Tr) {
            return posesArray(io::toCameraFrame(trajectoryOf(poses, "poses"), transformOf(Tr)));
        },
        py::arg("poses"), py::arg("Tr"), "LiDAR-frame poses to camera 0: Tr P Tr^-1");
    m.def(
        "to_lidar_frame",
        [](const py::object &poses, const Eigen::Matrix4d &Tr) {
            return posesArray(io::toLidarFrame(trajectoryOf(poses, "poses"), transformOf(Tr)));
        },
        py::arg("poses"), py::arg("Tr"), "Camera-0 poses to the LiDAR frame: Tr^-1 P Tr");

    py::class_<io::KittiSequence>(m, "KittiSequence",
                                  "A KITTI-layout sequence directory (velodyne/, poses, calib).")
        .def(py::init<path>(), py::arg("directory"))
        .def("__len__", &io::KittiSequence::size)
        .def_property_readonly("directory", &io::KittiSequence::directory)
        .def(
            "scan",
            [](const io::KittiSequence &s, std::size_t i) {
                std::vector<io::KittiPoint> scan = s.scan(i);
                const auto n = static_cast<py::ssize_t>(scan.size());
                std::vector<float> flat(reinterpret_cast<const float *>(scan.data()),
                                        reinterpret_cast<const float *>(scan.data()) + 4 * n);
                return ownedArray(std::move(flat), {n, 4});
            },
            py::arg("i"))
        .def(
            "labels",
            [](const io::KittiSequence &s, std::size_t i, const path &subdir) {
                auto labels = s.labels(i, subdir);
                const auto n = static_cast<py::ssize_t>(labels.size());
                return ownedArray(std::move(labels), {n});
            },
            py::arg("i"), py::arg("subdir") = path("labels"))
        .def("scan_path", &io::KittiSequence::scanPath, py::arg("i"))
        .def_property_readonly("has_poses", &io::KittiSequence::hasPoses)
        .def_property_readonly("poses",
                               [](const io::KittiSequence &s) { return posesArray(s.poses()); })
        .def_property_readonly("has_calib", &io::KittiSequence::hasCalib)
        .def_property_readonly("Tr", [](const io::KittiSequence &s) { return matrixOf(s.Tr()); })
        .def_property_readonly("has_times", &io::KittiSequence::hasTimes)
        .def_property_readonly("times", [](const io::KittiSequence &s) {
            std::vector<double> t = s.times();
            const auto n = static_cast<py::ssize_t>(t.size());
            return ownedArray(std::move(t), {n});
        });
}

void bindEval(py::module_ &m) {
    py::class_<eval::MetricSummary>(m, "MetricSummary", "Means over segments (NaN when none).")
        .def_readonly("translation_error_percent", &eval::MetricSummary::translation_error_percent)
        .def_readonly("rotation_error_deg_per_100m",
                      &eval::MetricSummary::rotation_error_deg_per_100m)
        .def_readonly("segments", &eval::MetricSummary::segments)
        .def("__repr__", [](const eval::MetricSummary &s) {
            return "MetricSummary(translation_error_percent=" + num(s.translation_error_percent) +
                   ", rotation_error_deg_per_100m=" + num(s.rotation_error_deg_per_100m) +
                   ", segments=" + std::to_string(s.segments) + ")";
        });
    m.def(
        "kitti_metric",
        [](const py::object &gt, const py::object &result) {
            return eval::summarize(
                eval::sequenceErrors(trajectoryOf(gt, "gt"), trajectoryOf(result, "result")));
        },
        py::arg("gt"), py::arg("result"),
        "The KITTI odometry metric (devkit port) of one result against its ground truth; each is "
        "an (N, 4, 4) / (N, 3, 4) / (N, 12) array or a KITTI pose file");
    m.def(
        "kitti_metric_pooled",
        [](const std::vector<std::pair<py::object, py::object>> &pairs) {
            std::vector<eval::SegmentError> all;
            for (const auto &[gt, result] : pairs) {
                const auto e =
                    eval::sequenceErrors(trajectoryOf(gt, "gt"), trajectoryOf(result, "result"));
                all.insert(all.end(), e.begin(), e.end());
            }
            return eval::summarize(all);
        },
        py::arg("pairs"), "The metric over all segments of several (gt, result) pairs, pooled");
    m.def(
        "per_length",
        [](const py::object &gt, const py::object &result) {
            py::dict d;
            for (const auto &row : eval::perLengthTable(eval::sequenceErrors(
                     trajectoryOf(gt, "gt"), trajectoryOf(result, "result")))) {
                d[py::float_(row.length)] = row.errors;
            }
            return d;
        },
        py::arg("gt"), py::arg("result"), "{length_m: MetricSummary} for 100..800 m");
    m.def(
        "final_position_error",
        [](const py::object &gt, const py::object &result) {
            return eval::finalPositionError(trajectoryOf(gt, "gt"), trajectoryOf(result, "result"));
        },
        py::arg("gt"), py::arg("result"));
}

}  // namespace
}  // namespace sage_icp::python

PYBIND11_MODULE(_core, m) {
    using namespace sage_icp::python;
    m.doc() = "sage_icp C++ core (use the sage_icp package)";
    py::register_exception<sage_icp::SettingError>(m, "SettingError", PyExc_ValueError);
    auto io_module = m.def_submodule("io", "KITTI file formats");
    py::register_exception<sage_icp::io::KittiFormatError>(io_module, "KittiFormatError",
                                                           PyExc_ValueError);
    auto eval_module = m.def_submodule("eval", "the KITTI odometry metric");
    bindResults(m);
    bindPipeline(m);
    bindIo(io_module);
    bindEval(eval_module);
#ifdef SAGE_ICP_VERSION
    m.attr("__version__") = SAGE_ICP_VERSION;
#endif
}

// The .pcd / .ply readers and ScanSequence (io/pcd.hpp, io/ply.hpp, io/scan_folder.hpp): round
// trips, files written by Open3D (tests/data/open3d, made by make_open3d_fixtures.py), every
// malformed-file error, and sage_icp_kitti on a folder of .pcd / .ply and on velodyne/, which must
// give the poses of the same scans as a KITTI sequence.
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "sage_icp/io/kitti.hpp"
#include "sage_icp/io/pcd.hpp"
#include "sage_icp/io/ply.hpp"
#include "sage_icp/io/scan_folder.hpp"
#include "synthetic_scene.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using Catch::Contains;
using sage_icp::io::KittiPoint;
using sage_icp::io::LabelledScan;
using sage_icp::io::ScanFormatError;

namespace {

using sage_icp::test::readText;
using sage_icp::test::writeBytes;

struct TempDir : sage_icp::test::TempDir {
    TempDir() : sage_icp::test::TempDir("scan_files") {}
};

template <typename F>
std::string errorOf(F &&f) {
    return sage_icp::test::errorOf<ScanFormatError>(std::forward<F>(f));
}

template <typename T>
std::string bytesOf(const std::vector<T> &v) {
    return std::string(reinterpret_cast<const char *>(v.data()), v.size() * sizeof(T));
}

/// Floats equal bit for bit, or both NaN (ascii "nan" need not keep a NaN's payload).
bool sameFloat(float a, float b) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return std::memcmp(&a, &b, sizeof(float)) == 0;
}

void checkSameScan(const LabelledScan &a, const LabelledScan &b) {
    REQUIRE(a.points.size() == b.points.size());
    CHECK(a.has_labels == b.has_labels);
    CHECK(a.has_times == b.has_times);
    CHECK(a.labels == b.labels);
    REQUIRE(a.times.size() == b.times.size());
    for (std::size_t i = 0; i < a.times.size(); ++i) {
        CHECK(std::memcmp(&a.times[i], &b.times[i], sizeof(double)) == 0);
    }
    for (std::size_t i = 0; i < a.points.size(); ++i) {
        const KittiPoint &p = a.points[i], &q = b.points[i];
        INFO("point " << i);
        CHECK(sameFloat(p.x, q.x));
        CHECK(sameFloat(p.y, q.y));
        CHECK(sameFloat(p.z, q.z));
        CHECK(sameFloat(p.intensity, q.intensity));
    }
}

/// Awkward values: signed zero, a denormal, float32's extremes, NaN, decimals with no short
/// binary form, labels with instance bits, times that are not sweep fractions.
LabelledScan awkwardScan(bool labels, bool times) {
    LabelledScan s;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float big = std::numeric_limits<float>::max(),
                tiny = std::numeric_limits<float>::denorm_min();
    s.points = {{0.1f, -0.0f, 3.3333333f, 0.0f},
                {big, -big, tiny, 1.0f},
                {nan, 2.0f, nan, 0.5f},
                {-123456.789f, 1e-30f, 7.0f, 0.25f}};
    s.has_labels = labels;
    s.has_times = times;
    if (labels) s.labels = {0u, 40u, (65535u << 16) | 252u, 0xFFFFFFFFu};
    if (times) s.times = {0.1, -1.5e9, 1.0 / 3.0, 123456789.123456789};
    return s;
}

fs::path fixture(const std::string &name) {
    return fs::path(SAGE_ICP_SOURCE_DIR) / "tests" / "data" / "open3d" / name;
}

// The closed forms of make_open3d_fixtures.py.
const std::uint32_t kFixtureLabels[6] = {40, 3 * 65536 + 10, 44, 50, 7 * 65536 + 252, 0};

void checkOpen3dFixture(const LabelledScan &s, bool intensity, bool labels, bool full_labels) {
    REQUIRE(s.points.size() == 6);
    CHECK(s.has_labels == labels);
    CHECK(s.has_times == labels);  // the fixtures with labels have times too
    for (std::size_t k = 0; k < 6; ++k) {
        const double i = static_cast<double>(k);
        INFO("point " << k);
        CHECK(s.points[k].x == static_cast<float>(0.5 * i - 1.25));
        CHECK(s.points[k].y == static_cast<float>(-2.0 + 0.25 * i * i));
        CHECK(s.points[k].z == static_cast<float>(0.125 * i));
        CHECK(s.points[k].intensity == (intensity ? static_cast<float>(i / 8.0) : 0.0f));
        if (labels) {
            CHECK(s.labels[k] == (full_labels ? kFixtureLabels[k] : kFixtureLabels[k] & 0xFFFFu));
            CHECK(s.times[k] == 0.125 * i);
        }
    }
}

}  // namespace

TEST_CASE("PCD and PLY round trip bit-exact, ascii and binary", "[io][scan_files]") {
    TempDir tmp;
    for (const bool labels : {false, true}) {
        for (const bool times : {false, true}) {
            const LabelledScan scan = awkwardScan(labels, times);
            INFO("labels " << labels << ", times " << times);
            const fs::path a = tmp.path / "a.pcd", b = tmp.path / "b.pcd";
            const fs::path c = tmp.path / "c.ply", d = tmp.path / "d.ply";
            sage_icp::io::writePcd(a, scan, sage_icp::io::PcdData::ascii);
            sage_icp::io::writePcd(b, scan, sage_icp::io::PcdData::binary);
            sage_icp::io::writePly(c, scan, sage_icp::io::PlyData::ascii);
            sage_icp::io::writePly(d, scan, sage_icp::io::PlyData::binary_little_endian);
            for (const fs::path &f : {a, b, c, d}) {
                INFO(f.filename().string());
                checkSameScan(sage_icp::io::readScanFile(f), scan);
            }
        }
    }
}

TEST_CASE("files written by Open3D read as Open3D wrote them", "[io][scan_files]") {
    // x y z t label intensity: float32 xyz, uint32 SemanticKITTI words, float64 t.
    checkOpen3dFixture(sage_icp::io::readPcd(fixture("o3d_ascii.pcd")), true, true, true);
    checkOpen3dFixture(sage_icp::io::readPcd(fixture("o3d_binary.pcd")), true, true, true);
    // float64 xyz, uint16 labels (the class only) and float32 'time'.
    checkOpen3dFixture(sage_icp::io::readPcd(fixture("o3d_f64_time.pcd")), true, true, false);
    checkOpen3dFixture(sage_icp::io::readPly(fixture("o3d_f64_time.ply")), true, true, false);
    // PLY with int32 labels (Open3D writes no uint32 to PLY).
    checkOpen3dFixture(sage_icp::io::readPly(fixture("o3d_ascii.ply")), true, true, true);
    checkOpen3dFixture(sage_icp::io::readPly(fixture("o3d_binary.ply")), true, true, true);
    // The legacy writer's normals and colours (rgb packed in a float; uchar red green blue) are
    // skipped; there is no intensity.
    checkOpen3dFixture(sage_icp::io::readPcd(fixture("o3d_legacy.pcd")), false, false, false);
    checkOpen3dFixture(sage_icp::io::readPly(fixture("o3d_legacy.ply")), false, false, false);
    // Open3D's binary_compressed is refused with a message saying so.
    const std::string message =
        errorOf([] { sage_icp::io::readPcd(fixture("o3d_compressed.pcd")); });
    CHECK_THAT(message, Contains(fixture("o3d_compressed.pcd").string() + ": "));
    CHECK_THAT(message, Contains("binary_compressed (LZF-compressed PCD) is not supported"));
}

TEST_CASE("malformed .pcd files name the file and the problem", "[io][scan_files]") {
    TempDir tmp;
    const auto header = [](const std::string &fields, const std::string &size,
                           const std::string &type, const std::string &points,
                           const std::string &data) {
        return "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type + "\nWIDTH " +
               points + "\nHEIGHT 1\nPOINTS " + points + "\nDATA " + data + "\n";
    };
    const std::string xyz = header("x y z", "4 4 4", "F F F", "2", "ascii");
    const std::string bin2 = header("x y z", "4 4 4", "F F F", "2", "binary");
    struct Case {
        std::string name, content, problem;
    };
    const std::vector<Case> cases = {
        {"empty", "", "file is empty"},
        {"no data line", "VERSION 0.7\nFIELDS x y z\n", "without a DATA line"},
        {"unknown keyword", "VERSION 0.7\nFOO 1\nDATA ascii\n", "unknown header keyword 'FOO'"},
        {"compressed", header("x y z", "4 4 4", "F F F", "1", "binary_compressed") + "xxxx",
         "DATA binary_compressed (LZF-compressed PCD) is not supported"},
        {"other data", header("x y z", "4 4 4", "F F F", "1", "zip"),
         "DATA 'zip' is not supported"},
        {"missing x", header("y z", "4 4", "F F", "1", "ascii") + "1 2\n",
         "no 'x' field (x, y and z are required)"},
        {"integer x", header("x y z", "2 4 4", "I F F", "1", "ascii") + "1 2 3\n",
         "field 'x' is int16; x, y and z must be float32 or float64"},
        {"float16", header("x y z", "4 4 2", "F F F", "1", "ascii") + "1 2 3\n",
         "field 'z': TYPE F with SIZE 2 is not supported"},
        {"size count", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n",
         "3 FIELDS but 2 SIZE"},
        {"points vs width",
         "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 2\nPOINTS 5\n"
         "DATA ascii\n",
         "POINTS 5 does not match WIDTH x HEIGHT = 3 x 2"},
        {"no points", header("x y z", "4 4 4", "F F F", "0", "ascii"), "contains no points"},
        {"ascii truncated", xyz + "1 2 3\n", "the header declares 2 points, the data has 1"},
        {"ascii extra line", xyz + "1 2 3\n4 5 6\n7 8 9\n",
         "line 11: more data than the 2 points of the header"},
        {"ascii count", xyz + "1 2 3\n4 5\n", "line 10: 2 values, expected 3 (one per field)"},
        {"ascii not a number", xyz + "1 2 3\n4 five 6\n", "line 10: 'five' is not a number"},
        {"ascii integer", header("x y z label", "4 4 4 4", "F F F U", "1", "ascii") + "1 2 3 4.5\n",
         "'4.5' is not an integer"},
        {"ascii range",
         header("x y z intensity", "4 4 4 1", "F F F U", "1", "ascii") + "1 2 3 300\n",
         "300 is out of the range of uint8"},
        {"negative label", header("x y z label", "4 4 4 4", "F F F I", "1", "ascii") + "1 2 3 -1\n",
         "label -1 of point 0 is not an integer in [0, 2^32)"},
        {"fractional float label",
         header("x y z label", "4 4 4 4", "F F F F", "1", "ascii") + "1 2 3 2.5\n",
         "label 2.5 of point 0 is not an integer"},
        {"beyond float32", header("x y z", "8 4 4", "F F F", "1", "ascii") + "1e300 2 3\n",
         "x of point 0 (1e+300) is outside the float32 range"},
        {"t and time",
         header("x y z t time", "4 4 4 4 4", "F F F F F", "1", "ascii") + "1 2 3 4 5\n",
         "fields 't' and 'time' both give the point time"},
        {"label count 2",
         "FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 2\n"
         "POINTS 1\nDATA ascii\n1 2 3 4 5\n",
         "field 'label' has 2 values per point; expected 1"},
        {"binary truncated", bin2 + std::string(20, '\0'),
         "binary data holds 20 bytes, but 2 points of 12 bytes need 24 (truncated)"},
        {"binary trailing", bin2 + std::string(25, '\0'),
         "1 bytes after the last of the 2 points (POINTS does not match the data)"},
        {"a field of 10^8 values",  // found by fuzz_pcd: once expanded value by value, 2 GiB
         "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 100000000\n"
         "POINTS 1\nDATA binary\n" +
             std::string(24, '\0'),
         "one point of the header's fields has 100000003 values (400000012 bytes), more than "
         "the 24 bytes of data"},
        {"binary huge",
         header("x y z", "4 4 4", "F F F", "4000000000000", "binary") + std::string(24, '\0'),
         "(truncated)"},
    };
    for (const Case &c : cases) {
        INFO(c.name);
        const fs::path file = tmp.path / "bad.pcd";
        writeBytes(file, c.content);
        const std::string message = errorOf([&] { sage_icp::io::readPcd(file); });
        CHECK_THAT(message, Contains(file.string() + ": "));
        CHECK_THAT(message, Contains(c.problem));
    }
    // And the well-formed variants of those headers read: COUNT and VERSION optional, '#'
    // comments, VIEWPOINT ignored, skipped fields of any count, CRLF line ends.
    const fs::path good = tmp.path / "good.pcd";
    writeBytes(good,
               "# comment\r\nFIELDS x y z hist label\r\nSIZE 4 4 4 1 4\r\nTYPE F F F U U\r\n"
               "COUNT 1 1 1 3 1\r\nWIDTH 1\r\nHEIGHT 2\r\nVIEWPOINT 1 2 3 1 0 0 0\r\nPOINTS 2\r\n"
               "DATA ascii\r\n1 2 3 7 8 9 65577\r\n\r\nnan +4 -5e-1 0 0 0 0\r\n");
    const LabelledScan s = sage_icp::io::readPcd(good);
    REQUIRE(s.points.size() == 2);
    CHECK(s.points[0].x == 1.0f);
    CHECK(std::isnan(s.points[1].x));
    CHECK(s.points[1].y == 4.0f);
    CHECK(s.points[1].z == -0.5f);
    CHECK(s.labels == std::vector<std::uint32_t>{65577u, 0u});
    CHECK_FALSE(s.has_times);
    // A float label field holding integers (as some converters write them) reads exactly; an
    // int32 't' is a time like any other.
    writeBytes(good, header("x y z label t", "4 4 4 4 4", "F F F F I", "1", "ascii") +
                         "1 2 3 65577 -12\n");
    const LabelledScan f = sage_icp::io::readPcd(good);
    CHECK(f.labels == std::vector<std::uint32_t>{65577u});
    CHECK(f.times == std::vector<double>{-12.0});
}

TEST_CASE("malformed .ply files name the file and the problem", "[io][scan_files]") {
    TempDir tmp;
    const std::string props = "property float x\nproperty float y\nproperty float z\n";
    const std::string ascii2 = "ply\nformat ascii 1.0\nelement vertex 2\n" + props + "end_header\n";
    const std::string bin2 =
        "ply\nformat binary_little_endian 1.0\nelement vertex 2\n" + props + "end_header\n";
    const std::string face = "element face 1\nproperty list uchar int vertex_indices\n";
    struct Case {
        std::string name, content, problem;
    };
    const std::vector<Case> cases = {
        {"empty", "", "file is empty"},
        {"not ply", "PLY\nformat ascii 1.0\n", "not a PLY file"},
        {"big endian",
         "ply\nformat binary_big_endian 1.0\nelement vertex 1\n" + props + "end_header\n" +
             std::string(12, '\0'),
         "binary_big_endian PLY is not supported"},
        {"unknown format", "ply\nformat zip 1.0\nend_header\n", "unknown PLY format 'zip'"},
        {"no end_header", "ply\nformat ascii 1.0\nelement vertex 1\n", "no end_header"},
        {"no format", "ply\nelement vertex 1\n" + props + "end_header\n1 2 3\n", "no 'format'"},
        {"no vertex", "ply\nformat ascii 1.0\n" + face + "end_header\n0\n", "no 'vertex' element"},
        {"no vertices", "ply\nformat ascii 1.0\nelement vertex 0\n" + props + "end_header\n",
         "contains no points"},
        {"unknown type", "ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n",
         "is not a property of a supported type"},
        {"unknown line", "ply\nformat ascii 1.0\nwhatever\nend_header\n", "unknown header line"},
        {"vertex list",
         "ply\nformat ascii 1.0\nelement vertex 1\n" + props +
             "property list uchar float extra\nend_header\n1 2 3 0\n",
         "vertex property 'extra' is a list"},
        {"missing x",
         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nproperty float z\n"
         "end_header\n1 2\n",
         "no 'x' field"},
        {"integer z",
         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
         "property int z\nend_header\n1 2 3\n",
         "field 'z' is int32; x, y and z must be float32 or float64"},
        {"ascii truncated", ascii2 + "1 2 3\n4 5\n",
         "the data ends within element 'vertex' (2 declared; truncated)"},
        {"ascii extra", ascii2 + "1 2 3\n4 5 6\n7\n", "line 10: data after the last element ('7')"},
        {"ascii not a number", ascii2 + "1 2 3\n4 x 6\n", "line 9: 'x' is not a number"},
        {"binary truncated", bin2 + std::string(23, '\0'),
         "binary data ends within the 2 vertices (truncated)"},
        {"binary trailing", bin2 + std::string(26, '\0'), "2 bytes after the last element"},
        {"binary face truncated",
         "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + props + face +
             "end_header\n" + std::string(12, '\0') + std::string("\x03\0\0\0\0", 5),
         "binary data ends within element 'face' (truncated)"},
        {"negative label",
         "ply\nformat ascii 1.0\nelement vertex 1\n" + props + "property int label\nend_header\n" +
             "1 2 3 -7\n",
         "label -7 of point 0 is not an integer in [0, 2^32)"},
    };
    for (const Case &c : cases) {
        INFO(c.name);
        const fs::path file = tmp.path / "bad.ply";
        writeBytes(file, c.content);
        const std::string message = errorOf([&] { sage_icp::io::readPly(file); });
        CHECK_THAT(message, Contains(file.string() + ": "));
        CHECK_THAT(message, Contains(c.problem));
    }
    // Faces before and after the vertices are skipped whole, in both encodings.
    const fs::path good = tmp.path / "good.ply";
    writeBytes(good, "ply\nformat ascii 1.0\ncomment c\n" + face + "element vertex 1\n" + props +
                         face + "end_header\n3 0 1 2\n1 2 3\n2 5 6\n");
    CHECK(sage_icp::io::readPly(good).points.at(0).z == 3.0f);
    const float xyz[3] = {1.0f, 2.0f, 3.0f};
    const std::int32_t indices[3] = {0, 1, 2};
    writeBytes(good, "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + props + face +
                         "end_header\n" + std::string(reinterpret_cast<const char *>(xyz), 12) +
                         "\x03" + std::string(reinterpret_cast<const char *>(indices), 12));
    CHECK(sage_icp::io::readPly(good).points.at(0).y == 2.0f);
}

TEST_CASE("ScanSequence takes a KITTI sequence, its velodyne/ folder or a folder of scans",
          "[io][scan_files]") {
    TempDir tmp;
    const std::vector<KittiPoint> points = {{1, 2, 3, 0.5f}, {4, 5, 6, 0.25f}};
    const fs::path seq = tmp.path / "seq";
    writeBytes(seq / "velodyne" / "000000.bin", bytesOf(points));
    writeBytes(seq / "velodyne" / "000001.bin", bytesOf(points));
    writeBytes(seq / "poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n");
    writeBytes(seq / "labels" / "000001.label", bytesOf(std::vector<std::uint32_t>{40, 50}));

    for (const fs::path &input : {seq, seq / "velodyne", seq / "velodyne" / ""}) {
        INFO(input.string());
        const sage_icp::io::ScanSequence s(input);
        CHECK(s.isKittiSequence());
        CHECK(s.directory() == seq);
        REQUIRE(s.size() == 2);
        CHECK(s.scanPath(1) == seq / "velodyne" / "000001.bin");
        CHECK(s.hasPoses());
        CHECK(s.poses().at(1).translation().x() == 1.0);
        CHECK(s.labels(1, 2) == std::vector<std::uint32_t>{40, 50});
        CHECK_THAT(errorOf([&] { s.labels(1, 3); }), Contains("2 labels but the scan"));
        const LabelledScan scan = s.scan(0);
        CHECK_FALSE(scan.has_labels);
        CHECK(std::memcmp(scan.points.data(), points.data(), 32) == 0);
    }

    // A folder of .pcd (any name, upper-case extensions too), in name order; other files ignored.
    const fs::path folder = tmp.path / "clouds";
    LabelledScan cloud;
    cloud.points = points;
    fs::create_directories(folder);
    sage_icp::io::writePcd(folder / "b.PCD", cloud);
    cloud.points[0].x = 9.0f;
    sage_icp::io::writePcd(folder / "a.pcd", cloud);
    writeBytes(folder / "notes.txt", "not a scan");
    const sage_icp::io::ScanSequence s(folder);
    CHECK_FALSE(s.isKittiSequence());
    CHECK_FALSE(s.hasPoses());
    CHECK_FALSE(s.hasCalib());
    REQUIRE(s.size() == 2);
    CHECK(s.scan(0).points[0].x == 9.0f);
    CHECK(s.scan(1).points[0].x == 1.0f);

    // A folder of .bin that is not a velodyne/ folder: KITTI scans without the KITTI extras.
    writeBytes(tmp.path / "bins" / "1.bin", bytesOf(points));
    writeBytes(tmp.path / "bins" / "0.bin", bytesOf(std::vector<KittiPoint>{points[1]}));
    const sage_icp::io::ScanSequence bins(tmp.path / "bins");
    CHECK_FALSE(bins.isKittiSequence());
    REQUIRE(bins.size() == 2);
    CHECK(bins.scan(0).points.size() == 1);
    CHECK(bins.scan(1).points.size() == 2);

    // A folder called velodyne with .pcd in it is a scan folder, not a KITTI sequence's.
    fs::create_directories(tmp.path / "other" / "velodyne");
    sage_icp::io::writePcd(tmp.path / "other" / "velodyne" / "0.pcd", cloud);
    CHECK_FALSE(sage_icp::io::ScanSequence(tmp.path / "other" / "velodyne").isKittiSequence());

    // Mixed formats, no scans, not a directory.
    sage_icp::io::writePly(folder / "c.ply", cloud);
    const std::string mixed = errorOf([&] { sage_icp::io::ScanSequence{folder}; });
    CHECK_THAT(mixed, Contains(folder.string() + ": holds both"));
    CHECK_THAT(mixed, Contains(".pcd ("));
    CHECK_THAT(mixed, Contains(".ply (c.ply)"));
    fs::create_directories(tmp.path / "empty");
    writeBytes(tmp.path / "empty" / "x.txt", "");
    CHECK_THAT(errorOf([&] { sage_icp::io::ScanSequence{tmp.path / "empty"}; }),
               Contains("empty: contains no .bin, .pcd or .ply scans"));
    CHECK_THAT(errorOf([&] { sage_icp::io::ScanSequence{tmp.path / "missing"}; }),
               Contains("missing: not a directory"));
    CHECK_THAT(errorOf([&] { sage_icp::io::ScanSequence{folder / "a.pcd"}; }),
               Contains("a.pcd: not a directory"));
}

TEST_CASE("sage_icp_kitti gives the same poses from .pcd, .ply, velodyne/ and the sequence",
          "[io][scan_files][tool]") {
    const fs::path tool = fs::path(SAGE_ICP_BINARY_DIR) / "examples" / "sage_icp_kitti";
    REQUIRE(fs::exists(tool));
    TempDir tmp;
    // A labelled sequence with per-point times: six frames through the synthetic scene.
    const auto scene = sage_icp::test::syntheticScene(11, 2);
    const fs::path seq = tmp.path / "seq";
    const fs::path pcd = tmp.path / "pcd", ply = tmp.path / "ply";
    for (const fs::path &d : {seq / "velodyne", seq / "labels", seq / "point_times", pcd, ply}) {
        fs::create_directories(d);
    }
    for (int k = 0; k < 6; ++k) {
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.translate(Eigen::Vector3d(0.9 * k, 0.04 * k * k, 0.0));
        pose.rotate(Eigen::AngleAxisd(0.02 * k, Eigen::Vector3d::UnitZ()));
        const auto seen = sage_icp::test::seenFrom(scene, pose);
        LabelledScan scan;
        scan.has_labels = scan.has_times = true;
        std::vector<float> times;
        for (std::size_t i = 0; i < seen.size(); ++i) {
            const auto &p = seen[i];
            scan.points.push_back({p.x, p.y, p.z, 0.5f});
            scan.labels.push_back(p.label | (static_cast<std::uint32_t>(i % 4) << 16));
            times.push_back(static_cast<float>((std::atan2(p.y, p.x) + M_PI) / (2.0 * M_PI)));
            scan.times.push_back(times.back());
        }
        char stem[16];
        std::snprintf(stem, sizeof(stem), "%06d", k);
        writeBytes(seq / "velodyne" / (std::string(stem) + ".bin"), bytesOf(scan.points));
        writeBytes(seq / "labels" / (std::string(stem) + ".label"), bytesOf(scan.labels));
        writeBytes(seq / "point_times" / (std::string(stem) + ".bin"), bytesOf(times));
        // Both encodings of each format, alternating.
        sage_icp::io::writePcd(
            pcd / ("scan_" + std::to_string(k) + ".pcd"), scan,
            k % 2 ? sage_icp::io::PcdData::ascii : sage_icp::io::PcdData::binary);
        sage_icp::io::writePly(
            ply / ("scan_" + std::to_string(k) + ".ply"), scan,
            k % 2 ? sage_icp::io::PlyData::binary_little_endian : sage_icp::io::PlyData::ascii);
    }
    const auto run = [&](const fs::path &input, const std::string &flags, const std::string &name) {
        const fs::path log = tmp.path / (name + ".log");
        const std::string command = tool.string() + " " + input.string() +
                                    " --config sage --threads 1 --no-kitti-correction " + flags +
                                    " --output " + (tmp.path / (name + ".txt")).string() + " > " +
                                    log.string() + " 2>&1";
        INFO(command << "\n" << readText(log));
        REQUIRE(std::system(command.c_str()) == 0);
        return readText(log);
    };
    CHECK_THAT(run(seq, "", "seq"), Contains("labels=gt poses=") && Contains("deskew=point_times"));
    CHECK_THAT(run(seq / "velodyne", "", "velodyne"),
               Contains("labels=gt poses=") && Contains("deskew=point_times"));
    CHECK_THAT(run(pcd, "", "pcd"), Contains("labels=gt poses=") && Contains("deskew=scan_times"));
    CHECK_THAT(run(ply, "", "ply"), Contains("labels=gt poses=") && Contains("deskew=scan_times"));
    const std::string expected = readText(tmp.path / "seq.txt");
    CHECK(readText(tmp.path / "velodyne.txt") == expected);
    CHECK(readText(tmp.path / "pcd.txt") == expected);
    CHECK(readText(tmp.path / "ply.txt") == expected);
    // The poses move, and the files' labels and times are what made them: without either the
    // poses differ.
    const auto poses = sage_icp::io::readKittiPoses(tmp.path / "seq.txt");
    REQUIRE(poses.size() == 6);
    CHECK(poses.back().translation().norm() > 4.0);
    run(pcd, "--labels none", "pcd_unlabelled");
    run(pcd, "--no-deskew", "pcd_skewed");
    CHECK(readText(tmp.path / "pcd_unlabelled.txt") != expected);
    CHECK(readText(tmp.path / "pcd_skewed.txt") != expected);

    // A later scan without the label field the first one has is an error naming it.
    LabelledScan bare;
    bare.points = {{1, 2, 3, 0}};
    sage_icp::io::writePcd(pcd / "scan_9.pcd", bare);
    const std::string command = tool.string() + " " + pcd.string() + " --output " +
                                (tmp.path / "x.txt").string() + " > " +
                                (tmp.path / "x.log").string() + " 2>&1";
    CHECK(WEXITSTATUS(std::system(command.c_str())) == 1);
    CHECK_THAT(readText(tmp.path / "x.log"),
               Contains("scan_9.pcd: no label field, but the first scan has one"));
}

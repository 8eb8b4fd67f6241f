// PCL's `.pcd` point-cloud files (format v0.7, also the v0.5 / v0.6 headers without VERSION or
// COUNT), DATA ascii and binary. Fields: x y z (float32 or float64, required), intensity, label
// (SemanticKITTI uint32 words or any integer type) and t or time (any numeric type), all optional;
// others (rgb, normals, ring, ...) are skipped. VIEWPOINT is ignored: the points are taken in the
// sensor frame, as odometry wants them. binary_compressed (LZF) is refused with a message saying
// so. Errors are KittiFormatError (= ScanFormatError): "<path>: <problem>".
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "sage_icp/io/scan_file.hpp"

namespace sage_icp::io {

enum class PcdData { ascii, binary };

namespace detail {

/// PCD's TYPE letter and SIZE as a ScalarType (I, U: 1, 2, 4, 8 bytes; F: 4, 8).
inline ScalarType pcdType(std::string_view type,
                          std::uint64_t size,
                          const std::string &field,
                          const std::filesystem::path &file) {
    if (type.size() == 1) {
        const char t = type[0];
        if (t == 'F' && size == 4) return ScalarType::f32;
        if (t == 'F' && size == 8) return ScalarType::f64;
        const int k = size == 1 ? 0 : size == 2 ? 1 : size == 4 ? 2 : size == 8 ? 3 : -1;
        if (k >= 0 && (t == 'I' || t == 'U')) {
            static const ScalarType ints[] = {ScalarType::i8, ScalarType::i16, ScalarType::i32,
                                              ScalarType::i64};
            static const ScalarType uints[] = {ScalarType::u8, ScalarType::u16, ScalarType::u32,
                                               ScalarType::u64};
            return t == 'I' ? ints[k] : uints[k];
        }
    }
    throw KittiFormatError(file, "field '" + field + "': TYPE " + std::string(type) +
                                     " with SIZE " + std::to_string(size) +
                                     " is not supported (I or U with 1, 2, 4 or 8; F with 4 or 8)");
}

}  // namespace detail

/// Reads a `.pcd` file. Every point the header declares must be there (POINTS, or WIDTH x HEIGHT,
/// which must agree when both are given), with exactly one value per field and count on each
/// ascii line; no data may follow. A file with no points is an error.
inline LabelledScan readPcd(const std::filesystem::path &file) {
    using namespace detail;
    const std::string bytes = readWholeFile(file);
    std::size_t pos = 0, line_no = 0;
    std::string_view line;
    std::vector<std::string_view> tok;
    std::vector<std::string> names;
    std::vector<std::string> types;
    std::vector<std::uint64_t> sizes, counts;
    bool have_fields = false, have_size = false, have_type = false, have_count = false;
    bool have_width = false, have_height = false, have_points = false;
    std::uint64_t width = 0, height = 0, points = 0;
    std::string data;
    while (data.empty()) {
        if (!nextLine(bytes, pos, line)) {
            throw KittiFormatError(file, "the header ends without a DATA line (not a PCD file?)");
        }
        ++line_no;
        splitViews(line, tok);
        if (tok.empty() || tok[0][0] == '#') continue;
        const std::string key(tok[0]);
        const std::string where = "line " + std::to_string(line_no) + " (" + key + ")";
        const auto values = [&](std::vector<std::uint64_t> &out) {
            out.clear();
            for (std::size_t k = 1; k < tok.size(); ++k)
                out.push_back(parseCount(tok[k], file, where));
        };
        const auto single = [&]() {
            if (tok.size() != 2) throw KittiFormatError(file, where + ": expected one value");
            return parseCount(tok[1], file, where);
        };
        if (key == "VERSION" || key == "VIEWPOINT") {
            continue;
        } else if (key == "FIELDS" || key == "COLUMNS") {
            names.assign(tok.begin() + 1, tok.end());
            have_fields = true;
        } else if (key == "SIZE") {
            values(sizes);
            have_size = true;
        } else if (key == "TYPE") {
            types.assign(tok.begin() + 1, tok.end());
            have_type = true;
        } else if (key == "COUNT") {
            values(counts);
            have_count = true;
        } else if (key == "WIDTH") {
            width = single();
            have_width = true;
        } else if (key == "HEIGHT") {
            height = single();
            have_height = true;
        } else if (key == "POINTS") {
            points = single();
            have_points = true;
        } else if (key == "DATA") {
            if (tok.size() != 2) throw KittiFormatError(file, where + ": expected one value");
            data = std::string(tok[1]);
        } else {
            throw KittiFormatError(file, "line " + std::to_string(line_no) +
                                             ": unknown header keyword '" + key +
                                             "' (not a PCD file?)");
        }
    }
    if (data == "binary_compressed") {
        throw KittiFormatError(file,
                               "DATA binary_compressed (LZF-compressed PCD) is not supported; "
                               "save it as binary or ascii (e.g. pcl_convert_pcd_ascii_binary "
                               "IN OUT 1)");
    }
    if (data != "ascii" && data != "binary") {
        throw KittiFormatError(file, "DATA '" + data + "' is not supported (ascii or binary)");
    }
    if (!have_fields || names.empty()) throw KittiFormatError(file, "no FIELDS in the header");
    if (!have_size || !have_type) throw KittiFormatError(file, "no SIZE or no TYPE in the header");
    if (!have_count) counts.assign(names.size(), 1);
    if (sizes.size() != names.size() || types.size() != names.size() ||
        counts.size() != names.size()) {
        throw KittiFormatError(file, std::to_string(names.size()) + " FIELDS but " +
                                         std::to_string(sizes.size()) + " SIZE, " +
                                         std::to_string(types.size()) + " TYPE and " +
                                         std::to_string(counts.size()) + " COUNT entries");
    }
    if (have_width && have_height) {
        const std::uint64_t wh = checkedProduct(width, height, file, "WIDTH x HEIGHT");
        if (have_points && points != wh) {
            throw KittiFormatError(
                file, "POINTS " + std::to_string(points) + " does not match WIDTH x HEIGHT = " +
                          std::to_string(width) + " x " + std::to_string(height));
        }
        if (!have_points) points = wh;
    } else if (!have_points) {
        throw KittiFormatError(file, "no POINTS (nor WIDTH and HEIGHT) in the header");
    }
    if (points == 0) throw KittiFormatError(file, "contains no points");

    std::vector<Field> fields(names.size());
    std::uint64_t record = 0, values_per_point = 0;
    for (std::size_t k = 0; k < names.size(); ++k) {
        fields[k].name = names[k];
        fields[k].type = pcdType(types[k], sizes[k], names[k], file);
        if (counts[k] == 0) {
            throw KittiFormatError(file, "field '" + names[k] + "' has COUNT 0");
        }
        fields[k].count = static_cast<std::size_t>(counts[k]);
        fields[k].offset = static_cast<std::size_t>(record);
        record += checkedProduct(sizes[k], counts[k], file, "the record size");
        values_per_point += counts[k];
        if (record > (std::uint64_t(1) << 32)) {
            throw KittiFormatError(file, "records of over 4 GiB per point");
        }
    }
    // Every value of a point takes at least a byte in either encoding: a header whose first point
    // alone could not fit in the file is refused before its fields are expanded value by value.
    const std::uint64_t available = bytes.size() - pos;
    if (available < (data == "binary" ? record : values_per_point)) {
        throw KittiFormatError(file, "one point of the header's fields has " +
                                         std::to_string(values_per_point) + " values (" +
                                         std::to_string(record) + " bytes), more than the " +
                                         std::to_string(available) + " bytes of data");
    }
    const FieldMap map = mapFields(fields, file);

    if (data == "binary") {
        if (available / record < points) {
            throw KittiFormatError(
                file, "binary data holds " + std::to_string(available) + " bytes, but " +
                          std::to_string(points) + " points of " + std::to_string(record) +
                          " bytes need " +
                          std::to_string(checkedProduct(points, record, file, "the data size")) +
                          " (truncated)");
        }
        if (available != points * record) {
            throw KittiFormatError(file, std::to_string(available - points * record) +
                                             " bytes after the last of the " +
                                             std::to_string(points) +
                                             " points (POINTS does not match the data)");
        }
        return decodeBinary(map, bytes.data() + pos, static_cast<std::size_t>(points),
                            static_cast<std::size_t>(record), file);
    }

    // ascii: one point per line (blank lines are skipped), each with every field's values.
    // Reserved for no more points than the data could hold: a header claiming billions of points
    // over a small file is an error, not an allocation.
    LabelledScan scan =
        makeScan(map, static_cast<std::size_t>(std::min<std::uint64_t>(points, bytes.size() / 2)));
    PointAssembler assembler(scan, file);
    std::uint64_t read = 0;
    while (nextLine(bytes, pos, line)) {
        ++line_no;
        splitViews(line, tok);
        if (tok.empty()) continue;
        const std::string where = "line " + std::to_string(line_no);
        if (read == points) {
            throw KittiFormatError(file, where + ": more data than the " + std::to_string(points) +
                                             " points of the header");
        }
        if (tok.size() != values_per_point) {
            throw KittiFormatError(file, where + ": " + std::to_string(tok.size()) +
                                             " values, expected " +
                                             std::to_string(values_per_point) + " (one per field)");
        }
        for (std::size_t k = 0; k < tok.size(); ++k) {
            const Scalar s = parseScalar(tok[k], map.types[k], file, where);
            assembler.set(map.roles[k], s);
        }
        assembler.finishPoint();
        ++read;
    }
    if (read != points) {
        throw KittiFormatError(file, "the header declares " + std::to_string(points) +
                                         " points, the data has " + std::to_string(read) +
                                         " (truncated)");
    }
    return scan;
}

/// Writes a scan as `.pcd` (v0.7): x y z intensity (float32), then label (uint32) and t (float64)
/// when the scan has them. Ascii values are written with enough digits to read back bit-exact.
inline void writePcd(const std::filesystem::path &file,
                     const LabelledScan &scan,
                     PcdData data = PcdData::binary) {
    detail::checkScanToWrite(scan, file);
    const std::string n = std::to_string(scan.points.size());
    std::string out =
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity";
    std::string size = "SIZE 4 4 4 4", type = "TYPE F F F F", count = "COUNT 1 1 1 1";
    if (scan.has_labels) out += " label", size += " 4", type += " U", count += " 1";
    if (scan.has_times) out += " t", size += " 8", type += " F", count += " 1";
    out += "\n" + size + "\n" + type + "\n" + count + "\nWIDTH " + n +
           "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA " +
           (data == PcdData::ascii ? "ascii" : "binary") + "\n";
    detail::appendScanData(out, scan, data == PcdData::binary);
    detail::writeWholeFile(file, out);
}

}  // namespace sage_icp::io

#include "field_reader.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <type_traits>

#include "field_writer.h"
#include "hdf5_util.h"

namespace nigori {

namespace fs = std::filesystem;

using hdf5::Check;
using hdf5::Handle;
using hdf5::QuietHdf5;

namespace {

static_assert(sizeof(Vec2) == 2 * sizeof(Real), "Vec2 arrays must be contiguous Real pairs");

double ReadDoubleAttribute(hid_t file, const char* name, const std::string& where) {
    Handle attr(H5Aopen(file, name, H5P_DEFAULT), H5Aclose,
                fmt::format("{}: no attribute {}", where, name));
    double value = 0;
    Check(H5Aread(attr.Get(), H5T_NATIVE_DOUBLE, &value),
          fmt::format("{}: cannot read attribute {}", where, name));
    return value;
}

/// Rows (and columns: 1 for rank 1) of a dataset.
std::pair<hsize_t, hsize_t> Shape(hid_t set, const std::string& what) {
    Handle space(H5Dget_space(set), H5Sclose, what);
    const int rank = H5Sget_simple_extent_ndims(space.Get());
    hsize_t dims[2] = {0, 1};
    if (rank < 1 || rank > 2) throw std::runtime_error(what + ": not a 1-D or 2-D dataset");
    H5Sget_simple_extent_dims(space.Get(), dims, nullptr);
    return {dims[0], rank == 1 ? 1 : dims[1]};
}

}  // namespace

FieldFileInfo ReadFieldFileInfo(const std::string& path) {
    QuietHdf5 quiet;
    Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                "cannot open field file " + path);
    FieldFileInfo info;
    info.path = path;
    info.time = ReadDoubleAttribute(file.Get(), "time", path);
    if (H5Aexists(file.Get(), "step") > 0) {
        Handle attr(H5Aopen(file.Get(), "step", H5P_DEFAULT), H5Aclose, path);
        Check(H5Aread(attr.Get(), H5T_NATIVE_INT64, &info.step), path + ": attribute step");
    }
    return info;
}

std::vector<FieldFileInfo> ListFieldFiles(const std::string& dir) {
    std::vector<FieldFileInfo> files;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        std::int64_t step = 0;
        if (!entry.is_regular_file() ||
            !FieldWriter::StepOfFileName(entry.path().filename().string(), step))
            continue;
        try {
            FieldFileInfo info = ReadFieldFileInfo(entry.path().string());
            info.step = step;
            files.push_back(std::move(info));
        } catch (const std::exception& e) {
            spdlog::warn("skipping {}: {}", entry.path().string(), e.what());
        }
    }
    if (ec) throw std::runtime_error(fmt::format("cannot list {}: {}", dir, ec.message()));
    std::sort(files.begin(), files.end(),
              [](const FieldFileInfo& a, const FieldFileInfo& b) { return a.step < b.step; });
    return files;
}

ParticleArrays ReadFieldFile(const std::string& path, const std::vector<std::string>& only) {
    QuietHdf5 quiet;
    Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                "cannot open field file " + path);
    hsize_t n = 0;
    {
        const std::string what = path + ": dataset /position";
        Handle set(H5Dopen2(file.Get(), "position", H5P_DEFAULT), H5Dclose, what);
        const auto [rows, cols] = Shape(set.Get(), what);
        if (cols != 2) throw std::runtime_error(what + " is not N x 2");
        n = rows;
    }
    ParticleArrays p;
    if (H5Aexists(file.Get(), "grain_classes") > 0) {
        // Grain-size classes (written by FieldWriter as comma-joined names).
        const std::string what = path + ": attribute grain_classes";
        Handle attr(H5Aopen(file.Get(), "grain_classes", H5P_DEFAULT), H5Aclose, what);
        Handle type(H5Aget_type(attr.Get()), H5Tclose, what);
        const std::size_t size = H5Tget_size(type.Get());
        if (size == 0 || size > 65536) throw std::runtime_error(what + " has an unusable size");
        std::string text(size, '\0');
        Check(H5Aread(attr.Get(), type.Get(), text.data()), what);
        text.resize(std::strlen(text.c_str()));
        std::vector<std::string> names;
        std::size_t start = 0;
        while (start <= text.size()) {
            const std::size_t comma = std::min(text.find(',', start), text.size());
            names.push_back(text.substr(start, comma - start));
            start = comma + 1;
        }
        std::vector<Real> d(names.size(), 0);
        if (H5Aexists(file.Get(), "grain_class_d") > 0) {
            const std::string dwhat = path + ": attribute grain_class_d";
            Handle dattr(H5Aopen(file.Get(), "grain_class_d", H5P_DEFAULT), H5Aclose, dwhat);
            Handle space(H5Aget_space(dattr.Get()), H5Sclose, dwhat);
            if (H5Sget_simple_extent_npoints(space.Get()) != static_cast<hssize_t>(d.size()))
                throw std::runtime_error(dwhat + " does not have one value per class");
            Check(H5Aread(dattr.Get(), hdf5::NativeReal(), d.data()), dwhat);
        }
        p.SetClasses(names, d);
    }
    for (hsize_t i = 0; i < n; ++i) p.Add(Vec2::Zero(), ParticleType::Fluid, 0, 0);

    std::vector<std::int32_t> buffer;
    for (const FieldInfo& f : p.Fields()) {
        if (!only.empty() && f.name != "position" && f.name != "type" &&
            std::find(only.begin(), only.end(), f.name) == only.end())
            continue;
        if (H5Lexists(file.Get(), f.name.c_str(), H5P_DEFAULT) <= 0) continue;
        const std::string what = fmt::format("{}: dataset /{}", path, f.name);
        Handle set(H5Dopen2(file.Get(), f.name.c_str(), H5P_DEFAULT), H5Dclose, what);
        const auto [rows, cols] = Shape(set.Get(), what);
        std::visit(
            [&](auto* vec) {
                using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
                constexpr hsize_t wanted = std::is_same_v<T, Vec2> ? 2 : 1;
                if (rows != n || cols != wanted) {
                    throw std::runtime_error(fmt::format("{} has shape {} x {}, expected {} x {}",
                                                         what, rows, cols, n, wanted));
                }
                if (n == 0) return;
                if constexpr (std::is_same_v<T, Real> || std::is_same_v<T, Vec2>) {
                    Check(H5Dread(set.Get(), hdf5::NativeReal(), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                  vec->data()),
                          what);
                } else if constexpr (std::is_same_v<T, std::int32_t>) {
                    Check(H5Dread(set.Get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                  vec->data()),
                          what);
                } else {
                    static_assert(std::is_same_v<T, std::uint8_t>);
                    buffer.resize(n);
                    Check(H5Dread(set.Get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                                  buffer.data()),
                          what);
                    std::transform(buffer.begin(), buffer.end(), vec->begin(),
                                   [](std::int32_t v) { return static_cast<std::uint8_t>(v); });
                }
            },
            f.data);
    }
    return p;
}

}  // namespace nigori

#include "field_writer.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <hdf5.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <regex>
#include <stdexcept>
#include <type_traits>

#include "hdf5_util.h"
#include "io/text_file.h"

namespace nigori {

namespace fs = std::filesystem;

using hdf5::Check;
using hdf5::Handle;
using hdf5::NativeReal;
using hdf5::QuietHdf5;

namespace {

static_assert(sizeof(Vec2) == 2 * sizeof(Real), "Vec2 arrays must be contiguous Real pairs");

constexpr const char* XdmfName = "fields.xmf";

void WriteStringAttribute(hid_t obj, const char* name, const std::string& value,
                          const std::string& where) {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose, where);
    Check(H5Tset_size(type.Get(), std::max<std::size_t>(value.size(), 1)), where);
    Check(H5Tset_strpad(type.Get(), H5T_STR_NULLTERM), where);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose, where);
    Handle attr(H5Acreate2(obj, name, type.Get(), space.Get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                where);
    Check(H5Awrite(attr.Get(), type.Get(), value.c_str()), where);
}

void WriteScalarAttribute(hid_t obj, const char* name, hid_t fileType, hid_t memType,
                          const void* value, const std::string& where) {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose, where);
    Handle attr(H5Acreate2(obj, name, fileType, space.Get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                where);
    Check(H5Awrite(attr.Get(), memType, value), where);
}

/// Create and write one dataset of n rows and `components` columns (1: rank-1 dataset).
void WriteDataset(hid_t file, const std::string& name, hid_t fileType, hid_t memType,
                  const void* data, std::size_t n, int components, const std::string& unit,
                  const std::string& where) {
    const std::string what = fmt::format("{}: dataset /{}", where, name);
    const hsize_t dims[2] = {static_cast<hsize_t>(n), static_cast<hsize_t>(components)};
    Handle space(H5Screate_simple(components == 1 ? 1 : 2, dims, nullptr), H5Sclose, what);
    Handle set(H5Dcreate2(file, name.c_str(), fileType, space.Get(), H5P_DEFAULT, H5P_DEFAULT,
                          H5P_DEFAULT),
               H5Dclose, what);
    if (n > 0) Check(H5Dwrite(set.Get(), memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), what);
    if (!unit.empty()) WriteStringAttribute(set.Get(), "unit", unit, what);
}

/// Read a field file's listing (time, number of points, datasets) for the XDMF index.
XdmfGrid ReadGrid(const fs::path& path, std::int64_t step) {
    const std::string where = path.string();
    Handle file(H5Fopen(where.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "cannot open");
    XdmfGrid grid;
    grid.step = step;
    grid.fileName = path.filename().string();
    {
        Handle attr(H5Aopen(file.Get(), "time", H5P_DEFAULT), H5Aclose, "no time attribute");
        Check(H5Aread(attr.Get(), H5T_NATIVE_DOUBLE, &grid.time), "cannot read time");
    }
    H5G_info_t info;
    Check(H5Gget_info(file.Get(), &info), "cannot list datasets");
    // Creation order keeps the registry order; fall back to names for files without it.
    H5_index_t index = H5_INDEX_CRT_ORDER;
    if (info.nlinks > 0 &&
        H5Lget_name_by_idx(file.Get(), ".", index, H5_ITER_INC, 0, nullptr, 0, H5P_DEFAULT) < 0) {
        H5Eclear2(H5E_DEFAULT);
        index = H5_INDEX_NAME;
    }
    bool havePosition = false, haveConnectivity = false;
    std::int64_t numPoints = -1;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        const ssize_t len =
            H5Lget_name_by_idx(file.Get(), ".", index, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
        if (len < 0) hdf5::Throw("cannot read a dataset name");
        std::string name(static_cast<std::size_t>(len) + 1, '\0');
        H5Lget_name_by_idx(file.Get(), ".", index, H5_ITER_INC, i, name.data(), name.size(),
                           H5P_DEFAULT);
        name.resize(static_cast<std::size_t>(len));

        Handle set(H5Dopen2(file.Get(), name.c_str(), H5P_DEFAULT), H5Dclose,
                   "cannot open dataset " + name);
        Handle space(H5Dget_space(set.Get()), H5Sclose, "no dataspace for " + name);
        Handle type(H5Dget_type(set.Get()), H5Tclose, "no type for " + name);
        hsize_t dims[2] = {0, 1};
        const int rank = H5Sget_simple_extent_ndims(space.Get());
        if (rank < 1 || rank > 2) continue;
        H5Sget_simple_extent_dims(space.Get(), dims, nullptr);
        if (rank == 2 && dims[1] != 2) continue;
        const H5T_class_t cls = H5Tget_class(type.Get());
        if (cls != H5T_FLOAT && cls != H5T_INTEGER) continue;
        const auto rows = static_cast<std::int64_t>(dims[0]);
        if (numPoints >= 0 && rows != numPoints) {
            throw std::runtime_error("datasets of different lengths");
        }
        numPoints = rows;
        if (name == "position") {
            havePosition = rank == 2 && cls == H5T_FLOAT;
            continue;
        }
        if (name == "connectivity") {
            haveConnectivity = rank == 1 && cls == H5T_INTEGER;
            continue;
        }
        grid.arrays.push_back({name, rank == 1 ? 1 : 2, cls == H5T_INTEGER,
                               static_cast<int>(H5Tget_size(type.Get()))});
    }
    if (!havePosition || !haveConnectivity) {
        throw std::runtime_error("no /position (N x 2) or /connectivity dataset");
    }
    grid.numPoints = numPoints;
    return grid;
}

std::string EscapeXml(const std::string& s) {
    std::string out;
    for (const char c : s) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&apos;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::string DataItem(const std::string& file, const std::string& dataset, std::int64_t n,
                     int components, bool integer, int precision) {
    const std::string dims =
        components == 1 ? fmt::format("{}", n) : fmt::format("{} {}", n, components);
    return fmt::format(R"(<DataItem Dimensions="{}" NumberType="{}" Precision="{}" Format="HDF">)"
                       R"({}:/{}</DataItem>)",
                       dims, integer ? "Int" : "Float", precision, EscapeXml(file),
                       EscapeXml(dataset));
}

/// Writes bytes to tmpPath and renames it to finalPath; on any failure removes tmpPath (an
/// earlier finalPath stays as it was) and throws std::runtime_error naming finalPath.
void WriteImage(const std::vector<char>& bytes, const fs::path& tmpPath,
                const fs::path& finalPath) {
    const auto fail = [&](const std::string& what, int err) {
        ::unlink(tmpPath.c_str());
        throw std::runtime_error(
            fmt::format("cannot write '{}': {}: {}", finalPath.string(), what, std::strerror(err)));
    };
    const int fd = ::open(tmpPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        const int err = errno;
        throw std::runtime_error(fmt::format("cannot write '{}': cannot create {}: {}",
                                             finalPath.string(), tmpPath.string(),
                                             std::strerror(err)));
    }
    const char* data = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
        const ssize_t put = ::write(fd, data, left);
        if (put < 0 && errno == EINTR) continue;
        if (put <= 0) {
            const int err = put < 0 ? errno : ENOSPC;
            ::close(fd);
            fail(fmt::format("{} of {} bytes written", bytes.size() - left, bytes.size()), err);
        }
        data += put;
        left -= static_cast<std::size_t>(put);
    }
    if (::close(fd) != 0) fail("closing it", errno);
    if (::rename(tmpPath.c_str(), finalPath.c_str()) != 0)
        fail("renaming " + tmpPath.string() + " to it", errno);
}

}  // namespace

FieldWriter::FieldWriter(std::string fieldsDir) : dir(std::move(fieldsDir)) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
        throw std::runtime_error(
            fmt::format("cannot create directory '{}': {}", dir, ec.message()));
    }
    Scan();
}

std::string FieldWriter::FileName(std::int64_t step) {
    return fmt::format("fields_{:08d}.h5", step);
}

std::string FieldWriter::XdmfPath() const { return (fs::path(dir) / XdmfName).string(); }

bool FieldWriter::StepOfFileName(const std::string& name, std::int64_t& step) {
    static const std::regex pattern(R"(fields_(\d{8,})\.h5)");
    std::smatch m;
    if (!std::regex_match(name, m, pattern)) return false;
    step = std::stoll(m[1].str());
    return true;
}

void FieldWriter::Scan() {
    QuietHdf5 quiet;
    for (const auto& entry : fs::directory_iterator(dir)) {
        std::int64_t step = 0;
        if (!entry.is_regular_file() || !StepOfFileName(entry.path().filename().string(), step))
            continue;
        try {
            grids.push_back(ReadGrid(entry.path(), step));
        } catch (const std::exception& e) {
            H5Eclear2(H5E_DEFAULT);
            spdlog::warn("field file '{}' is not listed in {}: {}", entry.path().string(), XdmfName,
                         e.what());
        }
    }
    std::sort(grids.begin(), grids.end(),
              [](const XdmfGrid& a, const XdmfGrid& b) { return a.step < b.step; });
}

void FieldWriter::Write(ParticleArrays& p, double time, std::int64_t step) {
    const std::size_t n = p.Size();
    const std::string name = FileName(step);
    const fs::path finalPath = fs::path(dir) / name;
    const fs::path tmpPath = fs::path(dir) / (name + ".tmp");
    const std::string where = finalPath.string();

    XdmfGrid grid;
    grid.step = step;
    grid.time = time;
    grid.numPoints = static_cast<std::int64_t>(n);
    grid.fileName = name;
    // The file is built in memory (HDF5's core driver, no backing store) and written out by
    // WriteImage: HDF5 never writes to the disk itself. On a full disk, HDF5's own writes failed
    // part-way through closing the file and crashed in its cleanup at exit (issue 15 item 7),
    // or closed a file with datasets missing without an error; a failed write of the image is
    // an ordinary I/O error instead, and no HDF5 object is left open.
    std::vector<char> image;
    {
        QuietHdf5 quiet;
        // The file's size, so the core driver allocates it in one piece: float64 per Real,
        // two per Vec2, int32 per integer, a header per dataset.
        std::size_t bytes = 65536 + 4 * n;  // superblock, root group, connectivity
        for (const FieldInfo& f : p.Fields()) {
            std::visit(
                [&](auto* vec) {
                    using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
                    const std::size_t each = std::is_same_v<T, Vec2>   ? 16
                                             : std::is_same_v<T, Real> ? 8
                                                                       : 4;
                    bytes += each * vec->size() + 1024;
                },
                f.data);
        }
        Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, where);
        Check(H5Pset_fapl_core(fapl.Get(), bytes, false), where);
        // Track creation order so a later scan lists datasets in registry order.
        Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose, where);
        Check(H5Pset_link_creation_order(fcpl.Get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
              where);
        Handle file(H5Fcreate(where.c_str(), H5F_ACC_TRUNC, fcpl.Get(), fapl.Get()), H5Fclose,
                    "cannot create " + where + " in memory");
        WriteScalarAttribute(file.Get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &time, where);
        WriteScalarAttribute(file.Get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &step, where);
        if (p.Classes() > 0) {
            // The grain-size classes, so that a reader knows concentration_<class> and
            // deposit_<class> (and a tool can list them): names joined by commas.
            std::string names;
            for (const std::string& c : p.classNames) names += (names.empty() ? "" : ",") + c;
            WriteStringAttribute(file.Get(), "grain_classes", names, where);
            // Their diameters (m), for the median grain size of a deposit.
            const hsize_t count = p.classD.size();
            Handle space(H5Screate_simple(1, &count, nullptr), H5Sclose, where);
            Handle attr(H5Acreate2(file.Get(), "grain_class_d", H5T_IEEE_F64LE, space.Get(),
                                   H5P_DEFAULT, H5P_DEFAULT),
                        H5Aclose, where);
            Check(H5Awrite(attr.Get(), hdf5::NativeReal(), p.classD.data()), where);
        }

        std::vector<std::int32_t> buffer;
        for (const FieldInfo& f : p.Fields()) {
            std::visit(
                [&](auto* vec) {
                    using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
                    if (vec->size() != n) {
                        throw std::runtime_error(
                            fmt::format("{}: field '{}' has {} values for {} particles", where,
                                        f.name, vec->size(), n));
                    }
                    if constexpr (std::is_same_v<T, Real>) {
                        WriteDataset(file.Get(), f.name, H5T_IEEE_F64LE, NativeReal(), vec->data(),
                                     n, 1, f.unit, where);
                        grid.arrays.push_back({f.name, 1, false, 8});
                    } else if constexpr (std::is_same_v<T, Vec2>) {
                        WriteDataset(file.Get(), f.name, H5T_IEEE_F64LE, NativeReal(), vec->data(),
                                     n, 2, f.unit, where);
                        if (f.name != "position") grid.arrays.push_back({f.name, 2, false, 8});
                    } else if constexpr (std::is_same_v<T, std::int32_t>) {
                        WriteDataset(file.Get(), f.name, H5T_STD_I32LE, H5T_NATIVE_INT32,
                                     vec->data(), n, 1, f.unit, where);
                        grid.arrays.push_back({f.name, 1, true, 4});
                    } else {
                        static_assert(std::is_same_v<T, std::uint8_t>);
                        buffer.assign(vec->begin(), vec->end());
                        WriteDataset(file.Get(), f.name, H5T_STD_I32LE, H5T_NATIVE_INT32,
                                     buffer.data(), n, 1, f.unit, where);
                        grid.arrays.push_back({f.name, 1, true, 4});
                    }
                },
                f.data);
        }
        buffer.resize(n);
        std::iota(buffer.begin(), buffer.end(), 0);
        WriteDataset(file.Get(), "connectivity", H5T_STD_I32LE, H5T_NATIVE_INT32, buffer.data(), n,
                     1, "", where);
        buffer = {};
        Check(H5Fflush(file.Get(), H5F_SCOPE_LOCAL), where);
        const ssize_t size = H5Fget_file_image(file.Get(), nullptr, 0);
        if (size <= 0) hdf5::Throw(where + ": no file image");
        image.resize(static_cast<std::size_t>(size));
        if (H5Fget_file_image(file.Get(), image.data(), image.size()) != size)
            hdf5::Throw(where + ": cannot copy the file image");
    }
    WriteImage(image, tmpPath, finalPath);

    // Superseded later steps (a run resumed from an earlier point) leave the index.
    std::erase_if(grids, [&](const XdmfGrid& g) { return g.step >= step; });
    grids.push_back(std::move(grid));
    WriteXdmf();
}

int FieldWriter::DropAfter(std::int64_t step) {
    int removed = 0;
    for (const XdmfGrid& g : grids) {
        if (g.step <= step) continue;
        std::error_code ec;
        fs::remove(fs::path(dir) / g.fileName, ec);
        ++removed;
    }
    std::erase_if(grids, [&](const XdmfGrid& g) { return g.step > step; });
    if (removed > 0 || fs::exists(XdmfPath())) WriteXdmf();
    return removed;
}

std::string FieldWriter::XdmfDocument(const std::vector<XdmfGrid>& grids) {
    std::string out;
    out += "<?xml version=\"1.0\" ?>\n";
    out += "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n";
    out += "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n";
    out += "  <Domain>\n";
    out += "    <Grid Name=\"fields\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const XdmfGrid& g : grids) {
        out += fmt::format("      <Grid Name=\"step_{:08d}\" GridType=\"Uniform\">\n", g.step);
        out += fmt::format("        <Time Value=\"{:.17g}\"/>\n", g.time);
        out += fmt::format(
            "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" "
            "NodesPerElement=\"1\">\n          {}\n        </Topology>\n",
            g.numPoints, DataItem(g.fileName, "connectivity", g.numPoints, 1, true, 4));
        out += fmt::format(
            "        <Geometry GeometryType=\"XY\">\n          {}\n        </Geometry>\n",
            DataItem(g.fileName, "position", g.numPoints, 2, false, 8));
        for (const XdmfArray& a : g.arrays) {
            out += fmt::format(
                "        <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">\n"
                "          {}\n        </Attribute>\n",
                EscapeXml(a.name), a.components == 1 ? "Scalar" : "Vector",
                DataItem(g.fileName, a.name, g.numPoints, a.components, a.integer, a.precision));
        }
        out += "      </Grid>\n";
    }
    out += "    </Grid>\n";
    out += "  </Domain>\n";
    out += "</Xdmf>\n";
    return out;
}

void FieldWriter::WriteXdmf() const {
    WriteFileAtomically(XdmfPath(), XdmfDocument(grids));  // the old index stays on failure
}

}  // namespace nigori

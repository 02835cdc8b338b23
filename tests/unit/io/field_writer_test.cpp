// FieldWriter: HDF5 contents bit for bit, the XDMF index, and resuming in a directory.
#include "io/field_writer.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "tests/support/file_size_limit.h"

namespace nigori {
namespace {

namespace fs = std::filesystem;

/// A fresh directory under the system temp dir, removed at the end of the test.
class TempDir {
  public:
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path = fs::temp_directory_path() / (std::string("nigori_io_") + info->test_suite_name() +
                                            "_" + info->name() + "_" + std::to_string(getpid()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    fs::path path;
};

ParticleArrays MakeParticles(int n, Real shift) {
    ParticleArrays p;
    for (int i = 0; i < n; ++i) {
        const auto t = static_cast<ParticleType>(i % 4);
        p.Add(Vec2(Real(0.1) * i + Real(1) / 3 + shift, Real(-0.7) * i / 7 + shift), t,
              Real(1000) + Real(i) / 3, i % 3);
        p.u.back() = Vec2(Real(1e-3) * i - shift, Real(2.5e10) / (i + 1));
        p.p.back() = Real(-12.345) + Real(i) * Real(1e-17) + shift;
        p.n.back() = Real(1) / (Real(7) + i) + shift;
        p.surface.back() = static_cast<std::uint8_t>(i % 2 == 0 ? 1 : 0);
    }
    p.id.back() = 123456789;  // ids need not be dense
    return p;
}

std::string ReadText(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::size_t Count(const std::string& text, const std::string& what) {
    std::size_t count = 0;
    for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) {
        ++count;
    }
    return count;
}

/// Reads one dataset of an HDF5 file as T, checking rank and shape.
template <class T>
std::vector<T> ReadDataset(hid_t file, const std::string& name, hsize_t rows, hsize_t cols) {
    const hid_t set = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    EXPECT_GE(set, 0) << name;
    if (set < 0) return {};
    const hid_t space = H5Dget_space(set);
    const int rank = H5Sget_simple_extent_ndims(space);
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(space, dims, nullptr);
    EXPECT_EQ(rank, cols == 1 ? 1 : 2) << name;
    EXPECT_EQ(dims[0], rows) << name;
    if (rank == 2) {
        EXPECT_EQ(dims[1], cols) << name;
    }

    const hid_t type = H5Dget_type(set);
    if constexpr (std::is_floating_point_v<T>) {
        EXPECT_EQ(H5Tget_class(type), H5T_FLOAT) << name;
        EXPECT_EQ(H5Tget_size(type), 8u) << name;  // float64 in the file
    } else {
        EXPECT_EQ(H5Tget_class(type), H5T_INTEGER) << name;
        EXPECT_EQ(H5Tget_size(type), 4u) << name;  // int32 in the file
    }
    std::vector<T> out(rows * cols);
    const hid_t memType = std::is_same_v<T, double>  ? H5T_NATIVE_DOUBLE
                          : std::is_same_v<T, float> ? H5T_NATIVE_FLOAT
                                                     : H5T_NATIVE_INT32;
    if (rows > 0) {
        EXPECT_GE(H5Dread(set, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), 0) << name;
    }
    H5Tclose(type);
    H5Sclose(space);
    H5Dclose(set);
    return out;
}

std::string ReadUnit(hid_t file, const std::string& dataset) {
    const hid_t attr = H5Aopen_by_name(file, dataset.c_str(), "unit", H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(attr, 0) << dataset;
    if (attr < 0) return {};
    const hid_t type = H5Aget_type(attr);
    std::string s(H5Tget_size(type), '\0');
    H5Aread(attr, type, s.data());
    H5Tclose(type);
    H5Aclose(attr);
    return std::string(s.c_str());
}

template <class T>
void ExpectSameBits(const std::vector<T>& expected, const void* actual, std::size_t count,
                    const std::string& name) {
    ASSERT_EQ(expected.size() * sizeof(T), count) << name;
    if (count == 0) return;  // memcmp must not see the null data() of an empty vector
    EXPECT_EQ(std::memcmp(expected.data(), actual, count), 0) << name << " differs";
}

/// Every registry field of p, read back from the file, is bit-identical.
void ExpectFileHolds(const fs::path& path, ParticleArrays& p, double time, std::int64_t step) {
    const hid_t file = H5Fopen(path.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(file, 0) << path;
    const hsize_t n = p.Size();

    double t = -1;
    const hid_t timeAttr = H5Aopen(file, "time", H5P_DEFAULT);
    ASSERT_GE(timeAttr, 0);
    H5Aread(timeAttr, H5T_NATIVE_DOUBLE, &t);
    H5Aclose(timeAttr);
    EXPECT_EQ(std::memcmp(&t, &time, sizeof t), 0) << "time attribute";
    std::int64_t s = -1;
    const hid_t stepAttr = H5Aopen(file, "step", H5P_DEFAULT);
    ASSERT_GE(stepAttr, 0);
    H5Aread(stepAttr, H5T_NATIVE_INT64, &s);
    H5Aclose(stepAttr);
    EXPECT_EQ(s, step);

    for (const FieldInfo& f : p.Fields()) {
        std::visit(
            [&](auto* vec) {
                using T = typename std::remove_pointer_t<decltype(vec)>::value_type;
                if constexpr (std::is_same_v<T, Real>) {
                    const auto back = ReadDataset<Real>(file, f.name, n, 1);
                    ExpectSameBits(back, vec->data(), vec->size() * sizeof(T), f.name);
                } else if constexpr (std::is_same_v<T, Vec2>) {
                    const auto back = ReadDataset<Real>(file, f.name, n, 2);
                    ExpectSameBits(back, vec->data(), vec->size() * sizeof(T), f.name);
                } else if constexpr (std::is_same_v<T, std::int32_t>) {
                    const auto back = ReadDataset<std::int32_t>(file, f.name, n, 1);
                    ExpectSameBits(back, vec->data(), vec->size() * sizeof(T), f.name);
                } else {
                    const auto back = ReadDataset<std::int32_t>(file, f.name, n, 1);
                    const std::vector<std::int32_t> widened(vec->begin(), vec->end());
                    ExpectSameBits(back, widened.data(), widened.size() * 4, f.name);
                }
                EXPECT_EQ(ReadUnit(file, f.name), f.unit) << f.name;
            },
            f.data);
    }
    const auto connectivity = ReadDataset<std::int32_t>(file, "connectivity", n, 1);
    for (hsize_t i = 0; i < connectivity.size(); ++i) {
        EXPECT_EQ(connectivity[i], static_cast<std::int32_t>(i));
    }
    H5Fclose(file);
}

TEST(FieldWriter, WritesEveryFieldBitForBit) {
    TempDir tmp;
    const fs::path dir = tmp.path / "fields";  // created by the writer
    FieldWriter writer(dir.string());
    ParticleArrays a = MakeParticles(7, 0);
    ParticleArrays b = MakeParticles(7, Real(0.125));
    writer.Write(a, 0.0, 0);
    writer.Write(b, 0.05, 10);

    ASSERT_TRUE(fs::exists(dir / "fields_00000000.h5"));
    ASSERT_TRUE(fs::exists(dir / "fields_00000010.h5"));
    ExpectFileHolds(dir / "fields_00000000.h5", a, 0.0, 0);
    ExpectFileHolds(dir / "fields_00000010.h5", b, 0.05, 10);
    // Nothing temporary is left behind.
    for (const auto& e : fs::directory_iterator(dir)) {
        EXPECT_EQ(e.path().extension(), e.path().filename() == "fields.xmf" ? ".xmf" : ".h5")
            << e.path();
    }
}

TEST(FieldWriter, AFailedWriteKeepsEverythingBeforeAndTheNextOneWorks) {
    // Issue 15 item 7: a write stopped part-way (a full disk; here the file-size limit, which
    // fails the same way with EFBIG) is an error naming the file; no partial or temporary file
    // is left, the earlier file and the index are as they were, and the writer still works.
    TempDir tmp;
    FieldWriter writer(tmp.path.string());
    ParticleArrays a = MakeParticles(2000, 0);
    ParticleArrays b = MakeParticles(2000, Real(0.25));
    writer.Write(a, 0.0, 0);
    const std::string first = ReadText(tmp.path / "fields_00000000.h5");
    const std::string index = ReadText(tmp.path / "fields.xmf");
    ASSERT_GT(first.size(), 40000u);

    std::string message;
    {
        const testing::FileSizeLimit limit(first.size() / 4);
        ASSERT_TRUE(limit.Set());
        try {
            writer.Write(b, 0.05, 10);
        } catch (const std::runtime_error& e) {
            message = e.what();
        }
    }

    const std::string file = (tmp.path / "fields_00000010.h5").string();
    EXPECT_NE(message.find("cannot write '" + file + "'"), std::string::npos) << message;
    EXPECT_FALSE(fs::exists(file));
    EXPECT_FALSE(fs::exists(file + ".tmp"));
    EXPECT_EQ(ReadText(tmp.path / "fields_00000000.h5"), first);
    EXPECT_EQ(ReadText(tmp.path / "fields.xmf"), index);
    ASSERT_EQ(writer.Grids().size(), 1u);

    writer.Write(b, 0.05, 10);
    ExpectFileHolds(file, b, 0.05, 10);
    EXPECT_EQ(writer.Grids().size(), 2u);
}

TEST(FieldWriter, XdmfListsBothFilesAndEveryField) {
    TempDir tmp;
    FieldWriter writer(tmp.path.string());
    ParticleArrays a = MakeParticles(5, 0);
    writer.Write(a, 0.0, 0);
    writer.Write(a, 0.05, 10);
    EXPECT_EQ(writer.XdmfPath(), (tmp.path / "fields.xmf").string());

    const std::string xmf = ReadText(tmp.path / "fields.xmf");
    EXPECT_NE(xmf.find("CollectionType=\"Temporal\""), std::string::npos);
    EXPECT_EQ(Count(xmf, "GridType=\"Uniform\""), 2u);
    EXPECT_EQ(Count(xmf, "TopologyType=\"Polyvertex\" NumberOfElements=\"5\""), 2u);
    EXPECT_EQ(Count(xmf, "GeometryType=\"XY\""), 2u);
    EXPECT_NE(xmf.find("<Time Value=\"0\"/>"), std::string::npos);
    EXPECT_NE(xmf.find("<Time Value=\"0.050000000000000003\"/>"), std::string::npos);
    for (const char* file : {"fields_00000000.h5", "fields_00000010.h5"}) {
        // References are relative to the XDMF file.
        // Every registry field plus /connectivity.
        EXPECT_EQ(Count(xmf, std::string(">") + file + ":/"), a.Fields().size() + 1) << file;
        EXPECT_NE(xmf.find(std::string(">") + file + ":/connectivity<"), std::string::npos);
        EXPECT_NE(xmf.find(std::string("Dimensions=\"5 2\" NumberType=\"Float\" Precision=\"8\" "
                                       "Format=\"HDF\">") +
                           file + ":/position<"),
                  std::string::npos);
    }
    EXPECT_EQ(xmf.find(tmp.path.string()), std::string::npos);  // no absolute paths

    for (const FieldInfo& f : a.Fields()) {
        if (f.name == "position") continue;
        const bool vector = std::holds_alternative<std::vector<Vec2>*>(f.data);
        const bool integer = std::holds_alternative<std::vector<std::int32_t>*>(f.data) ||
                             std::holds_alternative<std::vector<std::uint8_t>*>(f.data);
        const std::string attr = "<Attribute Name=\"" + f.name + "\" AttributeType=\"" +
                                 (vector ? "Vector" : "Scalar") + "\" Center=\"Node\">";
        EXPECT_EQ(Count(xmf, attr), 2u) << f.name;
        const std::string item = std::string("<DataItem Dimensions=\"") + (vector ? "5 2" : "5") +
                                 "\" NumberType=\"" + (integer ? "Int" : "Float") +
                                 "\" Precision=\"" + (integer ? "4" : "8") +
                                 "\" Format=\"HDF\">fields_00000010.h5:/" + f.name + "<";
        EXPECT_NE(xmf.find(item), std::string::npos) << item;
    }
}

TEST(FieldWriter, ResumedWriterKeepsEarlierGrids) {
    TempDir tmp;
    ParticleArrays a = MakeParticles(4, 0);
    std::vector<XdmfGrid> before;
    {
        FieldWriter writer(tmp.path.string());
        writer.Write(a, 0.0, 0);
        writer.Write(a, 0.5, 20);
        before = writer.Grids();
    }
    // Junk that merely looks like a field file is skipped.
    std::ofstream(tmp.path / "fields_00000030.h5") << "not hdf5";
    std::ofstream(tmp.path / "notes_00000040.h5") << "ignored";

    FieldWriter resumed(tmp.path.string());
    ASSERT_EQ(resumed.Grids().size(), 2u);
    // The rebuilt listing is what the first writer had, so the XDMF text is the same.
    EXPECT_EQ(FieldWriter::XdmfDocument(resumed.Grids()), FieldWriter::XdmfDocument(before));
    EXPECT_EQ(resumed.Grids()[1].time, 0.5);
    EXPECT_EQ(resumed.Grids()[1].numPoints, 4);

    resumed.Write(a, 0.75, 30);
    std::string xmf = ReadText(tmp.path / "fields.xmf");
    EXPECT_EQ(Count(xmf, "GridType=\"Uniform\""), 3u);
    EXPECT_NE(xmf.find(">fields_00000000.h5:/position<"), std::string::npos);
    EXPECT_NE(xmf.find(">fields_00000020.h5:/position<"), std::string::npos);
    EXPECT_NE(xmf.find(">fields_00000030.h5:/position<"), std::string::npos);

    // Going back to step 20 supersedes step 30 in the index.
    resumed.Write(a, 0.5, 20);
    xmf = ReadText(tmp.path / "fields.xmf");
    EXPECT_EQ(Count(xmf, "GridType=\"Uniform\""), 2u);
    EXPECT_EQ(xmf.find("fields_00000030.h5"), std::string::npos);
}

TEST(FieldWriter, EmptyParticleSet) {
    TempDir tmp;
    FieldWriter writer(tmp.path.string());
    ParticleArrays empty;
    writer.Write(empty, 1.0, 3);
    ExpectFileHolds(tmp.path / "fields_00000003.h5", empty, 1.0, 3);
    EXPECT_NE(ReadText(tmp.path / "fields.xmf").find("NumberOfElements=\"0\""), std::string::npos);
}

TEST(FieldWriter, MismatchedFieldLengthThrows) {
    TempDir tmp;
    FieldWriter writer(tmp.path.string());
    ParticleArrays a = MakeParticles(3, 0);
    a.p.pop_back();
    EXPECT_THROW(writer.Write(a, 0.0, 0), std::runtime_error);
    EXPECT_FALSE(fs::exists(tmp.path / "fields.xmf"));
    EXPECT_FALSE(fs::exists(tmp.path / "fields_00000000.h5"));
}

TEST(FieldWriter, FileNameIsZeroPadded) {
    EXPECT_EQ(FieldWriter::FileName(0), "fields_00000000.h5");
    EXPECT_EQ(FieldWriter::FileName(1234567), "fields_01234567.h5");
    EXPECT_EQ(FieldWriter::FileName(123456789), "fields_123456789.h5");
}

}  // namespace
}  // namespace nigori

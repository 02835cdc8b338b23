#pragma once
// Helpers of the replay tests: temporary directories, files, small cases as TOML text.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace nigori::replaytest {

namespace fs = std::filesystem;

/// A fresh directory under the system temp dir, removed at the end of the test.
class TempDir {
  public:
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = std::string("nigori_replay_") + info->test_suite_name() + "_" +
                           info->name() + "_" + std::to_string(getpid());
        for (char& ch : name) {
            if (ch == '/') ch = '_';
        }
        path = fs::temp_directory_path() / name;
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    fs::path operator/(const std::string& name) const { return path / name; }
    fs::path path;
};

inline std::string ReadFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

inline void WriteFile(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
}

inline bool Contains(const std::string& text, const std::string& what) {
    return text.find(what) != std::string::npos;
}

/// The Koshizuka-Oka dam break, coarse (10 particles across the column, 576 in all), with
/// outputs often enough that a run of 0.1 s has several of each.
inline std::string SmallDamBreakToml(double checkpointEvery = 0.025) {
    std::ostringstream s;
    s << "schema_version = 1\n"
      << "name = \"small_dam\"\n"
      << "[particles]\nspacing = 0.0146\n"
      << "[time]\nend = 1.0\n"
      << "[output]\nfield_every = 0.025\ndiagnostics_every = 0.01\ncheckpoint_every = "
      << checkpointEvery << "\n"
      << "[[fluid]]\nbox = [0.0, 0.0, 0.146, 0.292]\n"
      << "[[wall]]\npoints = [[0.0, 0.584], [0.0, 0.0], [0.584, 0.0], [0.584, 0.584]]\n"
      << "[[probe]]\nkind = \"front\"\n";
    return s.str();
}

/// Still water in a small tank: another case than the dam break.
inline std::string SmallHydrostaticToml() {
    return "schema_version = 1\n"
           "name = \"small_tank\"\n"
           "[particles]\nspacing = 0.02\n"
           "[time]\nend = 1.0\n"
           "[output]\ncheckpoint_every = 0.01\n"
           "[[fluid]]\nbox = [0.0, 0.0, 0.2, 0.1]\n"
           "[[wall]]\npoints = [[0.0, 0.2], [0.0, 0.0], [0.2, 0.0], [0.2, 0.2]]\n";
}

}  // namespace nigori::replaytest

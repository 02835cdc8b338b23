#pragma once
/// Particle sets with known fields for the render tests, and a guard that removes DISPLAY so
/// every test shows that rendering needs no X server.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/particles.h"

namespace nigori::render::testing {

/// Unsets DISPLAY (and WAYLAND_DISPLAY) for the whole test binary.
class NoDisplay : public ::testing::Environment {
  public:
    void SetUp() override {
        unsetenv("DISPLAY");
        unsetenv("WAYLAND_DISPLAY");
    }
};

/// A fresh directory under the system temp dir, removed at the end of the test.
class TempDir {
  public:
    /// Named after the running test (or, outside a test, after name).
    explicit TempDir(const std::string& name = "") {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        const std::string stem =
            info != nullptr ? std::string(info->test_suite_name()) + "_" + info->name() : name;
        path = std::filesystem::temp_directory_path() /
               ("nigori_render_" + stem + "_" + std::to_string(getpid()));
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::filesystem::path path;
};

/// ffprobe's "codec,width,height,frames" of the first video stream of a movie.
inline std::string Probe(const std::filesystem::path& movie) {
    const std::string cmd =
        "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
        "stream=codec_name,width,height,nb_read_frames -of csv=p=0 '" +
        movie.string() + "' 2>&1";
    std::FILE* pipe = popen(cmd.c_str(), "r");
    std::string out;
    char buffer[256];
    while (pipe != nullptr && std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
    if (pipe != nullptr) pclose(pipe);
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return out;
}

/// A W x H block of fluid on the lattice of spacing d0 (centres at (i + 1/2) d0), on a floor
/// of `layers` layers of wall and dummy particles below y = 0, with concentration c = f(x, y).
template <class F>
ParticleArrays Tank(double W, double H, double d0, F f, int layers = 3) {
    ParticleArrays p;
    const int nx = static_cast<int>(std::lround(W / d0)),
              ny = static_cast<int>(std::lround(H / d0));
    for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            const Vec2 x((i + 0.5) * d0, (j + 0.5) * d0);
            p.Add(x, ParticleType::Fluid, 1000, 0);
            p.c.back() = static_cast<Real>(f(x.x(), x.y()));
        }
    }
    for (int k = 0; k < layers; ++k) {
        for (int i = 0; i < nx; ++i) {
            p.Add(Vec2((i + 0.5) * d0, -(k + 0.5) * d0),
                  k == 0 ? ParticleType::Wall : ParticleType::Dummy, 1000, 1);
            p.normal.back() = Vec2(0, 1);
        }
    }
    return p;
}

}  // namespace nigori::render::testing

// MovieWriter: frames piped to ffmpeg come out as an H.264 MP4 that ffprobe reads back.
#include "render/movie_writer.h"

#include <gtest/gtest.h>

#include <string>

#include "tests/unit/render/render_test_support.h"

namespace nigori::render {
namespace {

TEST(MovieWriter, TenFramesReadBackWithFfprobe) {
    ASSERT_FALSE(FindFfmpeg().empty()) << "install the Debian package ffmpeg (tools/install-deps)";
    testing::TempDir dir;
    const std::string path = (dir.path / "ten.mp4").string();
    MovieWriter movie(path, 320, 240, 10);
    for (int k = 0; k < 10; ++k) {
        Image frame(320, 240);
        frame.FillRect(20 * k, 50, 20 * k + 40, 150, {200, 30, 30, 255});
        movie.Add(frame);
    }
    movie.Close();
    EXPECT_EQ(movie.Frames(), 10);
    EXPECT_EQ(testing::Probe(path), "h264,320,240,10");
}

TEST(MovieWriter, RejectsOddSizesAndWrongFrames) {
    testing::TempDir dir;
    const std::string path = (dir.path / "odd.mp4").string();
    EXPECT_THROW(MovieWriter(path, 321, 240, 25), std::invalid_argument);
    EXPECT_EQ(EvenSize(321), 322);
    EXPECT_EQ(EvenSize(320), 320);
    MovieWriter movie(path, 64, 64, 25);
    EXPECT_THROW(movie.Add(Image(32, 32)), std::invalid_argument);
}

TEST(MovieWriter, MissingFfmpegNamesThePackage) {
    testing::TempDir dir;
    const char* old = std::getenv("PATH");
    const std::string saved = old != nullptr ? old : "";
    setenv("PATH", dir.path.c_str(), 1);
    try {
        MovieWriter movie((dir.path / "x.mp4").string(), 64, 64, 25);
        ADD_FAILURE() << "no error without ffmpeg";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("Debian package ffmpeg"), std::string::npos);
    }
    setenv("PATH", saved.c_str(), 1);
}

TEST(MovieWriter, FfmpegFailureIsReported) {
    // A directory that does not exist: ffmpeg cannot open the output.
    MovieWriter movie("/nonexistent-dir/x.mp4", 64, 64, 25);
    try {
        for (int k = 0; k < 50; ++k) movie.Add(Image(64, 64));
        movie.Close();
        ADD_FAILURE() << "no error from ffmpeg";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("ffmpeg could not write"), std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace nigori::render

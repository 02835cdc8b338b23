#pragma once
// Helpers of the replay tests: temporary directories, files, small cases as TOML text.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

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

/// bin/nigori of this build.
inline const std::string& NigoriPath() {
    static const std::string path = std::string(NIGORI_BINARY_DIR) + "/bin/nigori";
    return path;
}

/// What a finished nigori process left.
struct Command {
    int exitCode = -1;
    std::string output;  ///< stdout and stderr
};

/// Starts bin/nigori with args, stdin from input, stdout and stderr into log; returns the
/// pid (0 if it could not start, with a test failure).
inline pid_t StartNigori(const std::vector<std::string>& args, const fs::path& log,
                         const fs::path& input = "/dev/null") {
    std::vector<std::string> all = {NigoriPath()};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, input.c_str(), O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, NigoriPath().c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
        ADD_FAILURE() << "cannot start " << NigoriPath();
        return 0;
    }
    return pid;
}

/// Waits for a process of StartNigori.
inline Command WaitNigori(pid_t pid, const fs::path& log) {
    Command c;
    if (pid == 0) return c;
    int status = 0;
    waitpid(pid, &status, 0);
    c.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    c.output = ReadFile(log);
    return c;
}

/// Runs bin/nigori to its end.
inline Command RunNigori(const std::vector<std::string>& args, const fs::path& log,
                         const fs::path& input = "/dev/null") {
    return WaitNigori(StartNigori(args, log, input), log);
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
           "[time]\nend = 1.0\nmax_dt = 0.001\n"  // 1 ms steps: checkpoints at steps 10, 20
           "[output]\ncheckpoint_every = 0.01\n"
           "[[fluid]]\nbox = [0.0, 0.0, 0.2, 0.1]\n"
           "[[wall]]\npoints = [[0.0, 0.2], [0.0, 0.0], [0.2, 0.0], [0.2, 0.2]]\n";
}

/// The newest checkpoint of SmallHydrostaticRun (step 20).
constexpr const char* SmallRunNewestCheckpoint = "checkpoint_0000000020.ckpt";

/// SmallHydrostaticToml run to t = 0.02 s in dir/base (one thread), with checkpoints at steps
/// 10 and 20; the run directory.
inline fs::path SmallHydrostaticRun(const TempDir& dir) {
    const fs::path casePath = dir / "tank.toml";
    WriteFile(casePath, SmallHydrostaticToml());
    const fs::path run = dir / "base";
    const Command c = RunNigori(
        {"run", casePath.string(), "-o", run.string(), "--until", "0.02", "-q", "--threads", "1"},
        dir / "base.log");
    EXPECT_EQ(c.exitCode, 0) << c.output;
    return run;
}

}  // namespace nigori::replaytest

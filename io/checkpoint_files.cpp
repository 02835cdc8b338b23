#include "io/checkpoint_files.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <regex>

namespace nigori {

namespace fs = std::filesystem;

std::string CheckpointFileName(std::int64_t step) {
    return fmt::format("checkpoint_{:010d}.ckpt", step);
}

std::vector<CheckpointFile> ListCheckpoints(const std::string& dir) {
    static const std::regex pattern(R"(checkpoint_(\d{10,18})\.ckpt)");
    std::vector<CheckpointFile> files;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return files;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        std::smatch m;
        if (entry.is_regular_file(ec) && std::regex_match(name, m, pattern)) {
            files.push_back({std::stoll(m[1].str()), entry.path().string()});
        }
    }
    std::sort(files.begin(), files.end(), [](const CheckpointFile& a, const CheckpointFile& b) {
        return a.step < b.step || (a.step == b.step && a.path < b.path);
    });
    return files;
}

int RemoveCheckpoints(const std::string& dir) {
    static const std::regex pattern(R"(checkpoint_\d{10,18}\.ckpt(\.tmp)?)");
    int removed = 0;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return 0;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        if (entry.is_regular_file(ec) &&
            std::regex_match(entry.path().filename().string(), pattern)) {
            fs::remove(entry.path());
            ++removed;
        }
    }
    return removed;
}

int PruneCheckpoints(const std::string& dir, int keep) {
    if (keep <= 0) return 0;
    const auto files = ListCheckpoints(dir);
    int removed = 0;
    for (std::size_t i = 0; i + static_cast<std::size_t>(keep) < files.size(); ++i) {
        fs::remove(files[i].path);
        ++removed;
    }
    return removed;
}

std::string RunDirectoryOf(const std::string& checkpointPath) {
    const fs::path folder = fs::path(checkpointPath).parent_path();
    if (folder.filename() != "checkpoints") return "";
    const fs::path run = folder.parent_path();
    return run.empty() ? "." : run.string();
}

}  // namespace nigori

#include "run/run_directory.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <stdexcept>

namespace nigori {

namespace fs = std::filesystem;

namespace {

/// The step of "checkpoint_<10 to 18 digits>.ckpt" (with suffix appended), else nullopt.
std::optional<std::int64_t> StepOf(const std::string& name, const std::string& suffix) {
    const std::string prefix = "checkpoint_";
    const std::string ending = ".ckpt" + suffix;
    if (name.size() < prefix.size() + ending.size() || name.rfind(prefix, 0) != 0 ||
        name.compare(name.size() - ending.size(), ending.size(), ending) != 0) {
        return std::nullopt;
    }
    const std::string digits =
        name.substr(prefix.size(), name.size() - prefix.size() - ending.size());
    if (digits.size() < 10 || digits.size() > 18 ||
        !std::all_of(digits.begin(), digits.end(),
                     [](char ch) { return ch >= '0' && ch <= '9'; })) {
        return std::nullopt;
    }
    return std::stoll(digits);
}

}  // namespace

std::string CheckpointFileName(std::int64_t step) {
    return fmt::format("checkpoint_{:010d}.ckpt", step);
}

std::vector<CheckpointFile> ListCheckpoints(const std::string& dir) {
    std::vector<CheckpointFile> files;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return files;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const auto step = StepOf(entry.path().filename().string(), "");
        if (step && entry.is_regular_file(ec)) files.push_back({*step, entry.path().string()});
    }
    std::sort(files.begin(), files.end(), [](const CheckpointFile& a, const CheckpointFile& b) {
        return a.step < b.step || (a.step == b.step && a.path < b.path);
    });
    return files;
}

int RemoveCheckpoints(const std::string& dir) {
    int removed = 0;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return 0;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        if (entry.is_regular_file(ec) && (StepOf(name, "") || StepOf(name, ".tmp"))) {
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

std::vector<CheckpointFile> RunDirectory::ListCheckpoints() const {
    return nigori::ListCheckpoints(Checkpoints().string());
}

void RunDirectory::Create() const {
    fs::create_directories(Fields());
    fs::create_directories(Checkpoints());
}

int RunDirectory::RemoveStaleFields() const {
    static const std::regex pattern(R"(fields_\d{8,}\.h5(\.tmp)?|fields\.xmf(\.tmp)?)");
    int removed = 0;
    std::error_code ec;
    if (!fs::is_directory(Fields(), ec)) return 0;
    for (const auto& entry : fs::directory_iterator(Fields())) {
        if (entry.is_regular_file() &&
            std::regex_match(entry.path().filename().string(), pattern)) {
            fs::remove(entry.path());
            ++removed;
        }
    }
    return removed;
}

bool RunDirectory::IsNewOrEmpty(const fs::path& path) {
    std::error_code ec;
    return !fs::exists(path, ec) || (fs::is_directory(path, ec) && fs::is_empty(path, ec));
}

void WriteTextFile(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace nigori

#include "run/lineage_tree.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "io/lineage.h"
#include "replay/checkpoint.h"
#include "run/run_directory.h"

namespace nigori {

namespace fs = std::filesystem;

namespace {

fs::path Key(const std::string& dir) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::absolute(dir), ec);
    return ec ? fs::absolute(dir).lexically_normal() : p;
}

/// A path for display: relative to the current directory when below it.
std::string Display(const fs::path& p) {
    std::error_code ec;
    const fs::path rel = fs::relative(p, fs::current_path(ec), ec);
    if (!ec && !rel.empty() && *rel.begin() != "..") return rel.string();
    return p.string();
}

std::string Number(double v) { return fmt::format("{:.6g}", v); }

struct Node {
    std::string shown;  ///< how the run is named in the tree
    fs::path key;
    Lineage lineage;
    bool found = true;  ///< false: a parent run that is referenced but not on disk
    std::vector<std::size_t> children;
};

std::string RunSummary(const Node& n) {
    if (!n.found) return "(not found)";
    std::string out = fmt::format("case '{}'", n.lineage.caseName);
    const auto files = ListCheckpoints((n.key / "checkpoints").string());
    if (files.empty()) {
        out += ", no checkpoints";
    } else {
        const CheckpointSummary first = ReadCheckpointHeader(files.front().path);
        const CheckpointSummary last = ReadCheckpointHeader(files.back().path);
        out += fmt::format(", {} checkpoint{}", files.size(), files.size() == 1 ? "" : "s");
        if (first.headerOk && last.headerOk) {
            out += files.size() == 1
                       ? fmt::format(" (t = {} s)", Number(last.time))
                       : fmt::format(" (t = {} .. {} s)", Number(first.time), Number(last.time));
        }
    }
    if (!n.lineage.resumes.empty()) {
        out += fmt::format(", resumed {} time{}", n.lineage.resumes.size(),
                           n.lineage.resumes.size() == 1 ? "" : "s");
    }
    return out;
}

std::string BranchSummary(const CheckpointParent& p) {
    std::string out =
        fmt::format("branched at t = {} s (step {}) from {}, state {}", Number(p.time), p.step,
                    fs::path(p.checkpoint).filename().string(), HashText(p.stateHash));
    if (p.changes.empty()) return out + "; settings unchanged";
    std::vector<std::string> changes;
    for (const KeyChangeRecord& c : p.changes) {
        changes.push_back(fmt::format("{} {} -> {}", c.key, c.from.empty() ? "(unset)" : c.from,
                                      c.to.empty() ? "(unset)" : c.to));
    }
    return out + "; changed " + fmt::format("{}", fmt::join(changes, ", "));
}

void Print(const std::vector<Node>& nodes, std::size_t i, const std::string& prefix, bool last,
           bool root, std::string& out) {
    const Node& n = nodes[i];
    const std::string branch = root ? "" : (last ? "└── " : "├── ");
    out += prefix + branch + n.shown + "  " + RunSummary(n) + "\n";
    const std::string inner = root ? "" : prefix + (last ? "    " : "│   ");
    if (n.lineage.parent) {
        out += inner + (n.children.empty() ? "  " : "│ ") + BranchSummary(*n.lineage.parent) + "\n";
    }
    for (std::size_t k = 0; k < n.children.size(); ++k) {
        Print(nodes, n.children[k], inner, k + 1 == n.children.size(), false, out);
    }
}

}  // namespace

std::string LineageTree(const std::vector<std::string>& dirs) {
    std::vector<Node> nodes;
    std::map<fs::path, std::size_t> index;
    for (const std::string& dir : dirs) {
        const fs::path key = Key(dir);
        if (index.count(key) > 0) continue;
        auto lineage = ReadLineage(dir);
        if (!lineage) {
            throw std::runtime_error(
                fmt::format("{}: no {} (not a run directory, or made before nigori kept lineage)",
                            dir, "lineage.toml"));
        }
        index[key] = nodes.size();
        nodes.push_back(Node{dir, key, std::move(*lineage), true, {}});
    }
    // Ancestors on disk that were not listed, then placeholders for missing ones.
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (!nodes[i].found || nodes[i].lineage.parentRun.empty()) continue;
        const fs::path parentKey = Key(nodes[i].lineage.parentRun);
        if (index.count(parentKey) > 0) continue;
        Node parent{Display(parentKey), parentKey, {}, false, {}};
        try {
            if (auto lineage = ReadLineage(parentKey.string())) {
                parent.lineage = std::move(*lineage);
                parent.found = true;
            }
        } catch (const std::runtime_error&) {
            // An unreadable ancestor is shown as not found.
        }
        index[parentKey] = nodes.size();
        nodes.push_back(std::move(parent));
    }
    std::vector<std::size_t> roots;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const std::string& parentRun = nodes[i].lineage.parentRun;
        if (!nodes[i].found || parentRun.empty()) {
            roots.push_back(i);
        } else {
            nodes[index.at(Key(parentRun))].children.push_back(i);
        }
    }
    const auto branchOrder = [&](std::size_t a, std::size_t b) {
        const auto& pa = nodes[a].lineage.parent;
        const auto& pb = nodes[b].lineage.parent;
        const double ta = pa ? pa->time : 0, tb = pb ? pb->time : 0;
        if (ta != tb) return ta < tb;
        return nodes[a].shown < nodes[b].shown;
    };
    for (Node& n : nodes) std::sort(n.children.begin(), n.children.end(), branchOrder);
    std::sort(roots.begin(), roots.end(),
              [&](std::size_t a, std::size_t b) { return nodes[a].shown < nodes[b].shown; });
    std::string out;
    for (const std::size_t r : roots) Print(nodes, r, "", true, true, out);
    return out;
}

}  // namespace nigori

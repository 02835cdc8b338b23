#include "io/lineage.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "io/checkpoint_files.h"

namespace nigori {

namespace fs = std::filesystem;

namespace {

constexpr const char* LineageFile = "lineage.toml";

std::uint64_t ParseHash(const std::string& text) {
    try {
        std::size_t used = 0;
        const auto v = std::stoull(text, &used, 16);
        if (used == text.size()) return v;
    } catch (const std::exception&) {
    }
    throw std::runtime_error(fmt::format("'{}' is not a 16-digit hex hash", text));
}

template <class T>
T Get(const toml::node_view<const toml::node>& node, const std::string& what) {
    const auto value = node.value<T>();
    if (!value) throw std::runtime_error(fmt::format("missing or mistyped '{}'", what));
    return *value;
}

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

std::string LineagePath(const std::string& runDir) {
    return (fs::path(runDir) / LineageFile).string();
}

std::string UtcNow() {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
    return text;
}

void WriteLineage(const std::string& runDir, const Lineage& l) {
    toml::table t;
    t.insert("format", "nigori-lineage");
    t.insert("version", 1);
    t.insert("run", l.run);
    t.insert("case", l.caseName);
    t.insert("created", l.created);
    if (l.parent) {
        const CheckpointParent& p = *l.parent;
        toml::table parent;
        parent.insert("run", l.parentRun);
        parent.insert("checkpoint", p.checkpoint);
        parent.insert("time", p.time);
        parent.insert("step", p.step);
        parent.insert("state_hash", HashText(p.stateHash));
        parent.insert("file_hash", HashText(p.fileHash));
        toml::array changed;
        for (const KeyChangeRecord& c : p.changes) {
            changed.push_back(toml::table{{"key", c.key}, {"from", c.from}, {"to", c.to}});
        }
        parent.insert("changed", std::move(changed));
        t.insert("parent", std::move(parent));
    }
    if (!l.resumes.empty()) {
        toml::array resumes;
        for (const ResumeRecord& r : l.resumes) {
            resumes.push_back(toml::table{
                {"checkpoint", r.checkpoint}, {"time", r.time}, {"step", r.step}, {"at", r.at}});
        }
        t.insert("resume", std::move(resumes));
    }
    const fs::path path = LineagePath(runDir);
    const fs::path tmp = path.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << "# nigori lineage: where this run came from (`nigori lineage OUT...` draws the "
               "tree)\n"
            << t << "\n";
        out.flush();
        if (!out) throw std::runtime_error("cannot write " + tmp.string());
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        throw std::runtime_error(fmt::format("cannot rename '{}' to '{}': {}", tmp.string(),
                                             path.string(), ec.message()));
    }
}

std::optional<Lineage> ReadLineage(const std::string& runDir) {
    const std::string path = LineagePath(runDir);
    std::error_code ec;
    if (!fs::exists(path, ec)) return std::nullopt;
    try {
        const toml::table t = toml::parse_file(path);
        const toml::node_view<const toml::node> root{&t};
        Lineage l;
        if (Get<std::string>(root["format"], "format") != "nigori-lineage") {
            throw std::runtime_error("not a nigori lineage file");
        }
        if (Get<std::int64_t>(root["version"], "version") != 1) {
            throw std::runtime_error("unsupported lineage version");
        }
        l.run = Get<std::string>(root["run"], "run");
        l.caseName = Get<std::string>(root["case"], "case");
        l.created = Get<std::string>(root["created"], "created");
        if (const auto parent = root["parent"]; parent.is_table()) {
            CheckpointParent p;
            l.parentRun = Get<std::string>(parent["run"], "parent.run");
            p.checkpoint = Get<std::string>(parent["checkpoint"], "parent.checkpoint");
            p.time = Get<double>(parent["time"], "parent.time");
            p.step = Get<std::int64_t>(parent["step"], "parent.step");
            p.stateHash = ParseHash(Get<std::string>(parent["state_hash"], "parent.state_hash"));
            p.fileHash = ParseHash(Get<std::string>(parent["file_hash"], "parent.file_hash"));
            if (const toml::array* changed = parent["changed"].as_array()) {
                for (const toml::node& c : *changed) {
                    const toml::node_view<const toml::node> v{&c};
                    p.changes.push_back({Get<std::string>(v["key"], "parent.changed.key"),
                                         Get<std::string>(v["from"], "parent.changed.from"),
                                         Get<std::string>(v["to"], "parent.changed.to")});
                }
            }
            l.parent = std::move(p);
        }
        if (const toml::array* resumes = root["resume"].as_array()) {
            for (const toml::node& r : *resumes) {
                const toml::node_view<const toml::node> v{&r};
                l.resumes.push_back({Get<std::string>(v["checkpoint"], "resume.checkpoint"),
                                     Get<double>(v["time"], "resume.time"),
                                     Get<std::int64_t>(v["step"], "resume.step"),
                                     Get<std::string>(v["at"], "resume.at")});
            }
        }
        return l;
    } catch (const toml::parse_error& e) {
        throw std::runtime_error(fmt::format("{}:{}:{}: {}", path, e.source().begin.line,
                                             e.source().begin.column, e.description()));
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
    }
}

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
                            dir, LineageFile));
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

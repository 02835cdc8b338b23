#include "io/lineage.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/text_file.h"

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
    if (l.until) t.insert("until", *l.until);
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
    std::ostringstream text;
    text << "# nigori lineage: where this run came from (`nigori lineage OUT...` draws the "
            "tree)\n"
         << t << "\n";
    WriteFileAtomically(path, text.str());  // the old lineage.toml stays on failure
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
        if (root["until"]) l.until = Get<double>(root["until"], "until");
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

}  // namespace nigori

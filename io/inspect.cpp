#include "io/inspect.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <map>

#include "case/case_loader.h"

namespace nigori {

namespace {

std::string JsonString(const std::string& s) {
    std::string out = "\"";
    for (const char ch : s) {
        const auto u = static_cast<unsigned char>(ch);
        switch (ch) {
            case '"':
                out += "\\\"";
                break;
            case '\\':
                out += "\\\\";
                break;
            case '\n':
                out += "\\n";
                break;
            case '\t':
                out += "\\t";
                break;
            case '\r':
                out += "\\r";
                break;
            default:
                if (u < 0x20 || u == 0x7f) {
                    out += fmt::format("\\u{:04x}", static_cast<unsigned>(u));
                } else {
                    out += ch;
                }
        }
    }
    return out + "\"";
}

std::string JsonNumber(double v) {
    return std::isfinite(v) ? fmt::format("{}", v) : std::string("null");
}

/// Particles per type from the stored "type" field.
std::map<std::string, std::uint64_t> CountTypes(const Checkpoint& c) {
    std::map<std::string, std::uint64_t> counts{
        {"fluid", 0}, {"wall", 0}, {"dummy", 0}, {"retired", 0}};
    for (const StoredField& f : c.fields) {
        if (f.name != "type" || f.element != FieldElement::UInt8) continue;
        for (const char t : f.bytes) {
            switch (static_cast<ParticleType>(static_cast<unsigned char>(t))) {
                case ParticleType::Fluid:
                    ++counts["fluid"];
                    break;
                case ParticleType::Wall:
                    ++counts["wall"];
                    break;
                case ParticleType::Dummy:
                    ++counts["dummy"];
                    break;
                case ParticleType::Retired:
                    ++counts["retired"];
                    break;
                case ParticleType::Inflow:  // listed only where an inlet's buffer is
                    ++counts["inflow"];
                    break;
            }
        }
    }
    return counts;
}

/// The case name from the stored text; "" if it does not load.
std::string CaseName(const Checkpoint& c, const std::string& path) {
    try {
        return LoadCaseString(c.caseText, path).name;
    } catch (const std::exception&) {
        return "";
    }
}

std::string ParentJson(const CheckpointParent& p) {
    std::string changes;
    for (const KeyChangeRecord& k : p.changes) {
        changes +=
            fmt::format("{}{{\"key\": {}, \"from\": {}, \"to\": {}}}", changes.empty() ? "" : ", ",
                        JsonString(k.key), JsonString(k.from), JsonString(k.to));
    }
    return fmt::format(
        "{{\"checkpoint\": {}, \"state_hash\": {}, \"file_hash\": {}, \"time\": {}, \"step\": {}, "
        "\"changed\": [{}]}}",
        JsonString(p.checkpoint), JsonString(HashText(p.stateHash)),
        JsonString(HashText(p.fileHash)), JsonNumber(p.time), p.step, changes);
}

std::string Json(const std::string& path, const CheckpointSummary& s) {
    const Checkpoint* c = s.checkpoint ? &*s.checkpoint : nullptr;
    const auto known = [&](const std::string& v) { return s.headerOk ? v : std::string("null"); };
    std::string out = "{";
    out += fmt::format("\"file\": {}", JsonString(path));
    out += fmt::format(", \"valid\": {}", s.problem.empty() ? "true" : "false");
    out += fmt::format(", \"problem\": {}",
                       s.problem.empty() ? std::string("null") : JsonString(s.problem));
    out += fmt::format(", \"format_version\": {}", known(std::to_string(s.formatVersion)));
    out += fmt::format(", \"writer\": {}", known(JsonString(s.writer)));
    out += fmt::format(", \"real_bytes\": {}", known(std::to_string(s.realBytes)));
    out += fmt::format(", \"endianness\": {}", known(JsonString(s.bigEndian ? "big" : "little")));
    out += fmt::format(", \"file_bytes\": {}", s.fileBytes);
    out += fmt::format(", \"time\": {}", known(JsonNumber(s.time)));
    out += fmt::format(", \"step\": {}", known(std::to_string(s.step)));
    out += fmt::format(", \"n_particles\": {}", known(std::to_string(s.particleCount)));
    out += fmt::format(", \"state_hash\": {}", known(JsonString(HashText(s.stateHash))));
    out += fmt::format(", \"checksum_ok\": {}", s.checksumOk ? "true" : "false");
    out += fmt::format(", \"checksum\": {}",
                       s.checksumOk ? JsonString(HashText(s.checksum)) : std::string("null"));
    if (c == nullptr) {
        out +=
            ", \"case\": null, \"particles\": null, \"counters\": null, \"parent\": null, "
            "\"fields\": null, \"settings\": null}";
        return out;
    }
    const std::string name = CaseName(*c, path);
    out += fmt::format(", \"case\": {}", name.empty() ? std::string("null") : JsonString(name));
    std::string types;
    for (const auto& [type, count] : CountTypes(*c)) {
        types += fmt::format("{}\"{}\": {}", types.empty() ? "" : ", ", type, count);
    }
    out += ", \"particles\": {" + types + "}";
    const SimulationCounters& k = c->counters;
    out += fmt::format(
        ", \"counters\": {{\"time\": {}, \"step\": {}, \"last_dt\": {}, \"last_iterations\": {}, "
        "\"last_residual\": {}, \"last_converged\": {}, \"sediment_initial\": {}, "
        "\"sediment_retired\": {}, \"front_pass_time\": {}}}",
        JsonNumber(k.time), k.step, JsonNumber(k.lastDt), k.lastIterations,
        JsonNumber(k.lastResidual), k.lastConverged ? "true" : "false",
        JsonNumber(k.sedimentInitial), JsonNumber(k.sedimentRetired),
        k.frontPassTime >= 0 ? JsonNumber(k.frontPassTime) : std::string("null"));
    const EnergyCounters& e = k.energy;
    out +=
        e.since < 0
            ? std::string(", \"energy\": null")
            : fmt::format(
                  ", \"energy\": {{\"since\": {}, \"potential0\": {}, \"kinetic0\": {}, "
                  "\"buoyant0\": {}, \"viscous\": {}, \"ds\": {}, \"shifting\": {}, \"other\": {}, "
                  "\"pressure\": {}, \"sediment\": {}, \"gravity\": {}, "
                  "\"projection_buoyant\": {}}}",
                  JsonNumber(e.since), JsonNumber(e.potential0), JsonNumber(e.kinetic0),
                  JsonNumber(e.buoyant0), JsonNumber(e.viscous), JsonNumber(e.ds),
                  JsonNumber(e.shifting), JsonNumber(e.other), JsonNumber(e.pressure),
                  JsonNumber(e.sediment), JsonNumber(e.gravity),
                  std::isnan(e.projectionBuoyant) ? std::string("null")
                                                  : JsonNumber(e.projectionBuoyant));
    out +=
        fmt::format(", \"parent\": {}", c->parent ? ParentJson(*c->parent) : std::string("null"));
    std::string fields;
    for (const StoredField& f : c->fields) {
        fields += fmt::format("{}{{\"name\": {}, \"type\": \"{}\", \"count\": {}, \"unit\": {}}}",
                              fields.empty() ? "" : ", ", JsonString(f.name),
                              FieldElementName(f.element), f.count, JsonString(f.unit));
    }
    out += ", \"fields\": [" + fields + "]";
    out += fmt::format(", \"settings\": {}", JsonString(c->caseText));
    return out + "}";
}

std::string Text(const std::string& path, const CheckpointSummary& s) {
    std::string out = fmt::format("checkpoint     {}\n", path);
    if (!s.headerOk) {
        out += fmt::format("problem        {}\n", s.problem);
        return out;
    }
    out += fmt::format("format         version {}, written by {}, {}-byte Real, {}-endian\n",
                       s.formatVersion, s.writer, s.realBytes, s.bigEndian ? "big" : "little");
    out += fmt::format("time           {} s, step {}\n", s.time, s.step);
    out += fmt::format("particles      {}", s.particleCount);
    if (s.checkpoint) {
        std::string types;
        for (const auto& [type, count] : CountTypes(*s.checkpoint)) {
            types += fmt::format("{}{} {}", types.empty() ? "" : ", ", count, type);
        }
        out += " (" + types + ")";
    }
    out += "\n";
    out += fmt::format("state hash     {}\n", HashText(s.stateHash));
    out += fmt::format("checksum       {}\n",
                       s.checksumOk ? "ok (" + HashText(s.checksum) + ")" : "MISMATCH or missing");
    if (!s.problem.empty()) {
        out += fmt::format("problem        {}\n", s.problem);
        return out;
    }
    const Checkpoint& c = *s.checkpoint;
    const std::string name = CaseName(c, path);
    out += fmt::format("case           {}\n", name.empty() ? "(does not load)" : "'" + name + "'");
    const SimulationCounters& k = c.counters;
    out += fmt::format(
        "counters       last dt {} s, last PPE {} iterations (residual {:.3e}, {}), sediment "
        "initial {} m^3/m, retired {} m^3/m; front reached the reference {}\n",
        k.lastDt, k.lastIterations, static_cast<double>(k.lastResidual),
        k.lastConverged ? "converged" : "not converged", k.sedimentInitial, k.sedimentRetired,
        k.frontPassTime >= 0 ? fmt::format("at t = {} s", k.frontPassTime) : "not yet");
    const EnergyCounters& e = k.energy;
    out +=
        e.since < 0
            ? std::string("energy         none stored (format version < 4)\n")
            : fmt::format(
                  "energy         since t = {} s (J/m): PE0 {}, KE0 {}, buoyant PE0 {}; removed "
                  "by viscosity {}, DS {}, shifting {}, other {}, pressure {}, sediment {}; "
                  "gravity's work {}; buoyant work of DS {}, shifting {}, other {}, sediment "
                  "{}, the projection {}\n",
                  e.since, e.potential0, e.kinetic0, e.buoyant0, e.viscous, e.ds, e.shifting,
                  e.other, e.pressure, e.sediment, e.gravity, e.dsBuoyant, e.shiftingBuoyant,
                  e.otherBuoyant, e.sedimentBuoyant,
                  std::isnan(e.projectionBuoyant) ? std::string("not stored (format version < 7)")
                                                  : fmt::format("{}", e.projectionBuoyant));
    if (c.parent) {
        const CheckpointParent& p = *c.parent;
        out +=
            fmt::format("parent         {} (t = {} s, step {}, state {}, file {})\n", p.checkpoint,
                        p.time, p.step, HashText(p.stateHash), HashText(p.fileHash));
        for (const KeyChangeRecord& r : p.changes) {
            out +=
                fmt::format("               changed {}: {} -> {}\n", r.key,
                            r.from.empty() ? "(unset)" : r.from, r.to.empty() ? "(unset)" : r.to);
        }
    } else {
        out += "parent         none (a run started with nigori run)\n";
    }
    out += "fields        ";
    for (const StoredField& f : c.fields) {
        out += fmt::format(" {} ({})", f.name, FieldElementName(f.element));
    }
    out += "\nsettings (the resolved case):\n";
    std::size_t begin = 0;
    while (begin < c.caseText.size()) {
        const std::size_t end = c.caseText.find('\n', begin);
        const std::string line =
            c.caseText.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
        out += "  " + line + "\n";
        if (end == std::string::npos) break;
        begin = end + 1;
    }
    return out;
}

}  // namespace

std::string InspectReport(const std::string& path, const CheckpointSummary& s, bool json) {
    return json ? Json(path, s) + "\n" : Text(path, s);
}

}  // namespace nigori

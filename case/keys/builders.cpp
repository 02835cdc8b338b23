/// The shared pieces of the key registry: the definition builder Base, the paths of keys and
/// values, and the TOML text of values, ranges and allowed values.
#include "case/keys/builders.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>

namespace nigori::casekeys {

std::string Vec2Text(const Vec2& p) {
    // Appended piece by piece: "literal" + std::string&& trips GCC 12's -Wrestrict.
    std::string text = "[";
    text += FormatReal(p.x());
    text += ", ";
    text += FormatReal(p.y());
    text += "]";
    return text;
}

std::string Quote(const std::string& s) {
    std::string out = "\"";
    for (char ch : s) {
        const auto u = static_cast<unsigned char>(ch);
        switch (ch) {
            case '"':
                out += "\\\"";
                break;
            case '\\':
                out += "\\\\";
                break;
            case '\b':
                out += "\\b";
                break;
            case '\t':
                out += "\\t";
                break;
            case '\n':
                out += "\\n";
                break;
            case '\f':
                out += "\\f";
                break;
            case '\r':
                out += "\\r";
                break;
            default:
                if (u < 0x20 || u == 0x7f) {
                    out += fmt::format("\\u{:04X}", static_cast<unsigned>(u));
                } else {
                    out += ch;
                }
        }
    }
    return out + "\"";
}

KeyDef Base(const std::string& path, KeyType type, std::string unit, std::string description) {
    KeyDef d;
    const auto block = path.find("[].");
    const auto dot = path.find('.');
    if (block != std::string::npos) {
        d.table = path.substr(0, block);
        d.inBlock = true;
        d.key = path.substr(block + 3);
    } else if (dot != std::string::npos) {
        d.table = path.substr(0, dot);
        d.key = path.substr(dot + 1);
    } else {
        d.key = path;
    }
    d.type = type;
    d.unit = std::move(unit);
    d.description = std::move(description);
    return d;
}

std::string ValuePath(const std::string& table, bool inBlock, std::size_t index,
                      const std::string& key) {
    if (table.empty()) {
        return key;
    }
    if (inBlock) {
        return fmt::format("{}[{}].{}", table, index, key);
    }
    return table + "." + key;
}

std::string KeyDef::Path() const {
    if (table.empty()) {
        return key;
    }
    return table + (inBlock ? "[]." : ".") + key;
}

std::string FormatReal(Real v) {
    std::string s = fmt::format("{}", v);
    if (const auto e = s.find('e'); e != std::string::npos) {
        // "1e-06" -> "1e-6": drop the exponent's leading zeros (and a "+").
        std::string exponent = s.substr(e + 1);
        const bool negative = !exponent.empty() && exponent.front() == '-';
        exponent.erase(0, exponent.find_first_not_of("+-"));
        exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
        s = s.substr(0, e + 1) + (negative ? "-" : "") + exponent;
    } else if (s.find_first_of(".n") == std::string::npos) {
        s += ".0";  // "1" -> "1.0", so that it reads back as a float; not "inf" or "nan"
    }
    return s;
}

std::string FormatValue(const KeyValue& v) {
    switch (static_cast<KeyType>(v.index())) {
        case KeyType::Boolean:
            return std::get<bool>(v) ? "true" : "false";
        case KeyType::Integer:
            return std::to_string(std::get<std::int64_t>(v));
        case KeyType::Real:
            return FormatReal(std::get<Real>(v));
        case KeyType::String:
            return Quote(std::get<std::string>(v));
        case KeyType::Vec2:
            return Vec2Text(std::get<Vec2>(v));
        case KeyType::Box: {
            const auto& b = std::get<Box>(v);
            return fmt::format("[{}, {}, {}, {}]", FormatReal(b[0]), FormatReal(b[1]),
                               FormatReal(b[2]), FormatReal(b[3]));
        }
        case KeyType::Points: {
            std::vector<std::string> parts;
            for (const auto& p : std::get<std::vector<Vec2>>(v)) {
                parts.push_back(Vec2Text(p));
            }
            return fmt::format("[{}]", fmt::join(parts, ", "));
        }
        case KeyType::Formulas2: {
            // A number written as one, a formula as a string.
            const auto item = [](const std::string& t) {
                double number = 0;
                const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), number);
                if (ec == std::errc() && end == t.data() + t.size() && std::isfinite(number))
                    return FormatReal(static_cast<Real>(number));
                return Quote(t);
            };
            const auto& f = std::get<Formulas>(v);
            return fmt::format("[{}, {}]", item(f[0]), item(f[1]));
        }
        case KeyType::Formula:
            break;  // no alternative of its own (a Real or a std::string)
    }
    return "";
}

bool InRange(double v, const Range& r) {
    if (r.lower.active && !(r.lower.inclusive ? v >= r.lower.value : v > r.lower.value)) {
        return false;
    }
    if (r.upper.active && !(r.upper.inclusive ? v <= r.upper.value : v < r.upper.value)) {
        return false;
    }
    return true;
}

std::string RangeText(const Range& r) {
    if (r.lower.active && r.upper.active) {
        return fmt::format("{}{}, {}{}", r.lower.inclusive ? "[" : "(", r.lower.value,
                           r.upper.value, r.upper.inclusive ? "]" : ")");
    }
    if (r.lower.active) {
        return fmt::format("{} {}", r.lower.inclusive ? ">=" : ">", r.lower.value);
    }
    if (r.upper.active) {
        return fmt::format("{} {}", r.upper.inclusive ? "<=" : "<", r.upper.value);
    }
    return "";
}

std::string AllowedText(const KeyDef& d) {
    std::vector<std::string> parts;
    if (!d.choices.empty()) {
        std::vector<std::string> quoted;
        for (const auto& choice : d.choices) {
            quoted.push_back(Quote(choice));
        }
        parts.push_back(fmt::format("{}", fmt::join(quoted, " | ")));
    }
    if (const std::string range = RangeText(d.range); !range.empty()) {
        parts.push_back(range);
    }
    if (!d.allowedText.empty()) {
        parts.push_back(d.allowedText);
    }
    return fmt::format("{}", fmt::join(parts, "; "));
}

}  // namespace nigori::casekeys

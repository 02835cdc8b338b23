#pragma once
/// The case-file fuzzer of issue 15: text-level mutants of the shipped cases (cases/*.toml),
/// each run by bin/nigori (to --until 0.01 s, at most 20 steps) in a child process under an
/// address-space limit and a wall limit.
/// The property: no mutant crashes, hangs or allocates beyond the limit, and every refusal
/// names the file (FILE:LINE:COL, or FILE: KEY for a key that has no line).
///
/// Mutant i of seed s is a pure function of (s, i, the shipped cases): a std::mt19937_64
/// seeded with std::seed_seq{s, i}, and no std::*_distribution (their output differs between
/// standard libraries). A failure prints s, i and what was mutated, and keeps the mutant in
/// NIGORI_BINARY_DIR/fuzz_failures.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "case/case_loader.h"

namespace nigori::fuzz {

namespace fs = std::filesystem;

/// A shipped case: its file name and text.
struct SourceCase {
    std::string name;
    std::string text;
};

/// cases/*.toml of the source tree, sorted by name (so the mutants do not depend on the order
/// of the directory listing).
inline std::vector<SourceCase> ShippedCases(const fs::path& dir) {
    std::vector<SourceCase> cases;
    for (const auto& entry : fs::directory_iterator(dir)) {
        if (entry.path().extension() != ".toml") continue;
        std::ifstream in(entry.path(), std::ios::binary);
        std::stringstream ss;
        ss << in.rdbuf();
        cases.push_back({entry.path().filename().string(), ss.str()});
    }
    std::sort(cases.begin(), cases.end(),
              [](const SourceCase& a, const SourceCase& b) { return a.name < b.name; });
    return cases;
}

struct Mutant {
    std::string text;
    std::string description;  ///< the base case and every mutation, in order
};

/// Makes mutant `index` of `seed` from the shipped cases and the keys of the case format.
class CaseMutator {
  public:
    CaseMutator(std::vector<SourceCase> cases, std::vector<KeyDoc> keys)
        : cases_(std::move(cases)), keys_(std::move(keys)) {}

    Mutant Make(std::uint64_t seed, std::uint64_t index) const {
        std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                          static_cast<std::uint32_t>(index),
                          static_cast<std::uint32_t>(index >> 32)};
        Rng rng(seq);
        const SourceCase& base = cases_[Pick(rng, cases_.size())];
        Mutant m{base.text, base.name};
        const std::size_t count = 1 + Pick(rng, 3);
        for (std::size_t k = 0; k < count; ++k) {
            m.description += "; ";
            m.description += Mutate(rng, m.text);
        }
        return m;
    }

  private:
    using Rng = std::mt19937_64;

    static std::size_t Pick(Rng& rng, std::size_t n) {
        return n == 0 ? 0 : static_cast<std::size_t>(rng() % n);
    }
    template <typename T, std::size_t N>
    static const T& PickOf(Rng& rng, const std::array<T, N>& items) {
        return items[Pick(rng, N)];
    }

    /// Shown text of a piece of a mutant: printable, at most 60 characters.
    static std::string Shown(const std::string& s) {
        std::string out;
        for (const char ch : s.substr(0, 60)) {
            const auto u = static_cast<unsigned char>(ch);
            if (u >= 0x20 && u < 0x7f) {
                out += ch;
            } else {
                static const char* hex = "0123456789abcdef";
                out += "\\x";
                out += hex[u >> 4];
                out += hex[u & 15];
            }
        }
        if (s.size() > 60) out += "...(" + std::to_string(s.size()) + " bytes)";
        return "'" + out + "'";
    }

    static std::vector<std::string> Lines(const std::string& text) {
        std::vector<std::string> lines;
        std::size_t start = 0;
        while (start <= text.size()) {
            const std::size_t end = text.find('\n', start);
            if (end == std::string::npos) {
                lines.push_back(text.substr(start));
                break;
            }
            lines.push_back(text.substr(start, end - start));
            start = end + 1;
        }
        return lines;
    }

    static std::string Join(const std::vector<std::string>& lines) {
        std::string text;
        for (std::size_t i = 0; i < lines.size(); ++i) {
            if (i > 0) text += '\n';
            text += lines[i];
        }
        return text;
    }

    /// Lines of the form `key = value`: their indices.
    static std::vector<std::size_t> Assignments(const std::vector<std::string>& lines) {
        std::vector<std::size_t> found;
        for (std::size_t i = 0; i < lines.size(); ++i) {
            const std::string& l = lines[i];
            const auto eq = l.find('=');
            if (eq != std::string::npos && !l.empty() && l[0] != '#' && l[0] != '[') {
                found.push_back(i);
            }
        }
        return found;
    }

    /// Every number token of text: (start, length).
    static std::vector<std::pair<std::size_t, std::size_t>> Numbers(const std::string& text) {
        std::vector<std::pair<std::size_t, std::size_t>> found;
        const auto digit = [](char ch) { return ch >= '0' && ch <= '9'; };
        const auto word = [](char ch) {
            return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '_';
        };
        std::size_t i = 0;
        while (i < text.size()) {
            const bool sign =
                (text[i] == '-' || text[i] == '+') && i + 1 < text.size() && digit(text[i + 1]);
            if ((digit(text[i]) || sign) && (i == 0 || !word(text[i - 1]))) {
                std::size_t j = i + 1;
                while (j < text.size() && (digit(text[j]) || text[j] == '.' || text[j] == 'e' ||
                                           text[j] == 'E' || text[j] == '_' ||
                                           ((text[j] == '-' || text[j] == '+') &&
                                            (text[j - 1] == 'e' || text[j - 1] == 'E')))) {
                    ++j;
                }
                found.emplace_back(i, j - i);
                i = j;
            } else {
                ++i;
            }
        }
        return found;
    }

    static constexpr std::array<const char*, 32> ExtremeNumbers = {"0",
                                                                   "-1",
                                                                   "1e308",
                                                                   "-1e308",
                                                                   "nan",
                                                                   "inf",
                                                                   "-inf",
                                                                   "1e-320",
                                                                   "5e-324",
                                                                   "2147483648",
                                                                   "-2147483649",
                                                                   "9223372036854775807",
                                                                   "9223372036854775808",
                                                                   "-9223372036854775808",
                                                                   "4294967296",
                                                                   "1e-12",
                                                                   "1e12",
                                                                   "0.0",
                                                                   "-0.0",
                                                                   "1",
                                                                   "1e400",
                                                                   "0x7fffffff",
                                                                   "1_000_000",
                                                                   "3.0e+2",
                                                                   "+1",
                                                                   "1e-3",
                                                                   "0.5",
                                                                   "100",
                                                                   "1e-7",
                                                                   "-1e-320",
                                                                   "2",
                                                                   "1e6"};

    static constexpr std::array<const char*, 30> OtherValues = {
        "\"text\"",
        "\"\"",
        "true",
        "false",
        "[1, 2]",
        "[]",
        "[[]]",
        "{ a = 1 }",
        "{}",
        "1979-05-27T07:32:00Z",
        "07:32:00",
        "[\"a\", 1]",
        "[[0.0, 0.0]]",
        "[0.0]",
        "[nan, nan, nan, nan]",
        "[1e308, -1e308, 1e308, 1e308]",
        "[0.0, 0.0, 0.0, 0.0]",
        "[-1e308, -1e308, 1e308, 1e308]",
        "[[0.0, 0.0], [0.0, 0.0]]",
        "[[0.0, 0.0], [1e300, 0.0], [1e300, 1e300]]",
        "[[nan, 0.0], [1.0, inf]]",
        "[[0.0, 1.0], [0.0, 0.0], [2147483648.0, 0.0], [2147483648.0, 1.0]]",
        "[0.0, 0.0, 1e-320, 1e-320]",
        "[1.0, 1.0, 0.0, 0.0]",
        "[0, 0, 1, 1]",
        "\"none\"",
        "\"model_1\"",
        "\"k_epsilon\"",
        "'''multi\nline'''",
        "\"\\u0000\""};

    static constexpr std::array<const char*, 14> InsertedLines = {
        "unknown_key = 1",
        "[unknown_table]",
        "[[unknown_block]]",
        "[particles.sub]",
        "[[fluid]]",
        "[[wall]]",
        "[[probe]]",
        "[slope_tank]",
        "[sediment]",
        "spacing = 0.01",
        "box = [0.0, 0.0, 1.0, 1.0]",
        "points = [[0.0, 1.0], [0.0, 0.0], [1.0, 0.0]]",
        "kind = \"pressure\"",
        "a.b.c = 1"};

    static constexpr std::array<std::string_view, 10> BadBytes = {"\xff",
                                                                  "\xc3\x28",
                                                                  "\xed\xa0\x80",
                                                                  "\xf4\x90\x80\x80",
                                                                  "\xc0\xaf",
                                                                  "\x80",
                                                                  std::string_view("\0", 1),
                                                                  "\r",
                                                                  "\x1b[2J",
                                                                  "\xef\xbb\xbf"};

    static std::string Trimmed(const std::string& s) {
        const auto a = s.find_first_not_of(" \t\r");
        if (a == std::string::npos) return "";
        const auto b = s.find_last_not_of(" \t\r");
        return s.substr(a, b - a + 1);
    }

    /// A value for a key of type `type` whose allowed values are `allowed`: an extreme, an
    /// edge of the range, or one of its allowed strings.
    static std::string ValueFor(Rng& rng, const std::string& type, const std::string& allowed) {
        static constexpr std::array<const char*, 24> Reals = {
            "0.0",   "-1.0", "1e308", "-1e308", "nan",    "inf",          "1e-320", "5e-324",
            "1e-12", "1e-9", "1e-5",  "1e-3",   "0.1",    "0.5",          "1.0",    "2.0",
            "10.0",  "1e5",  "1e12",  "-0.0",   "1e-300", "2147483648.0", "0.01",   "100.0"};
        static constexpr std::array<const char*, 10> Integers = {"0",
                                                                 "-1",
                                                                 "1",
                                                                 "2",
                                                                 "2147483647",
                                                                 "2147483648",
                                                                 "4294967296",
                                                                 "100000000",
                                                                 "9223372036854775807",
                                                                 "-9223372036854775808"};
        static constexpr std::array<const char*, 10> Vec2s = {
            "[0.0, 0.0]",       "[nan, 0.0]",     "[1e308, -1e308]", "[-1.0, 1.0]",
            "[1e-320, 1e-320]", "[0.0, -9.81e6]", "[1e300, 1e300]",  "[1.0, 0.0]",
            "[-1e300, -1e300]", "[0.0, 1.0]"};
        static constexpr std::array<const char*, 10> Boxes = {
            "[0.0, 0.0, 1e-3, 1e-3]", "[0.0, 0.0, 100.0, 100.0]", "[-1e6, -1e6, 1e6, 1e6]",
            "[0.0, 0.0, 0.0, 0.0]",   "[1.0, 1.0, 0.0, 0.0]",     "[0.0, 0.0, 0.5, 2147483648.0]",
            "[nan, 0.0, 1.0, 1.0]",   "[0.0, 0.0, 1e-320, 1.0]",  "[-1e300, -1e300, 1e300, 1e300]",
            "[0.0, 0.0, 0.05, 0.05]"};
        static constexpr std::array<const char*, 10> Points = {
            "[[0.0, 1.0], [0.0, 0.0], [1.0, 0.0]]",
            "[[0.0, 0.0]]",
            "[[0.0, 0.0], [0.0, 0.0]]",
            "[[0.0, 0.0], [1e300, 0.0]]",
            "[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]",
            "[[nan, 0.0], [1.0, 0.0]]",
            "[[0.0, 0.0], [1e6, 0.0], [1e6, 1e6], [0.0, 1e6]]",
            "[[0.0, 0.0], [1e-9, 0.0]]",
            "[[0.0, 1.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]",
            "[[-1e-3, 0.0], [1e-3, 0.0], [-1e-3, 1e-9], [1e-3, 1e-9]]"};
        if (type == "boolean") return Pick(rng, 2) == 0 ? "true" : "false";
        if (type == "integer") return PickOf(rng, Integers);
        if (type == "real") return PickOf(rng, Reals);
        if (type == "[x, y]") return PickOf(rng, Vec2s);
        if (type == "[x0, y0, x1, y1]") return PickOf(rng, Boxes);
        if (type == "[[x, y], ...]") return PickOf(rng, Points);
        // Mostly an allowed value (another model, solver, ...), else an odd string.
        std::vector<std::string> strings;
        for (std::size_t q = allowed.find('"'); q != std::string::npos;) {
            const std::size_t e = allowed.find('"', q + 1);
            if (e == std::string::npos) break;
            strings.push_back(allowed.substr(q, e - q + 1));
            q = allowed.find('"', e + 1);
        }
        static constexpr std::array<const char*, 8> Odd = {
            "\"\"",      "\"bogus\"", "\"1600x600\"", "\"16384x16384\"",
            "\"16x16\"", "\"0x0\"",   "\"../../x\"",  "\"velocity\""};
        if (strings.empty() || Pick(rng, 3) == 0) return PickOf(rng, Odd);
        return strings[Pick(rng, strings.size())];
    }

    /// Sets a key of the case format to an edge value, in its table or block: the value of the
    /// key where it is given, else a new line under the table's header (a new table or block
    /// at the end if the case has none). The file stays valid TOML, so the mutant reaches the
    /// key checks, the estimates and the run.
    std::string SetKey(Rng& rng, std::vector<std::string>& lines) const {
        const KeyDoc& k = keys_[Pick(rng, keys_.size())];
        const std::string value = ValueFor(rng, k.type, k.allowed);
        std::string table, key = k.path;
        bool block = false;
        if (const auto b = k.path.find("[]."); b != std::string::npos) {
            table = k.path.substr(0, b);
            key = k.path.substr(b + 3);
            block = true;
        } else if (const auto dot = k.path.rfind('.'); dot != std::string::npos) {
            table = k.path.substr(0, dot);
            key = k.path.substr(dot + 1);
        }
        const std::string header = table.empty() ? ""
                                   : block       ? "[[" + table + "]]"
                                                 : "[" + table + "]";
        std::vector<std::size_t> headers;  // where the table's entries start
        if (table.empty()) {
            headers.push_back(0);
        } else {
            for (std::size_t i = 0; i < lines.size(); ++i) {
                if (Trimmed(lines[i].substr(0, lines[i].find('#'))) == header)
                    headers.push_back(i + 1);
            }
        }
        const std::string what = k.path + " = " + value;
        if (headers.empty()) {
            lines.push_back(header);
            lines.push_back(key + " = " + value);
            return "set " + what + " (new " + header + " at the end)";
        }
        const std::size_t start = headers[Pick(rng, headers.size())];
        for (std::size_t i = start; i < lines.size(); ++i) {
            const std::string t = Trimmed(lines[i]);
            if (!t.empty() && t[0] == '[') break;
            const auto eq = t.find('=');
            if (eq != std::string::npos && Trimmed(t.substr(0, eq)) == key) {
                lines[i] = key + " = " + value;
                return "set " + what + " (line " + std::to_string(i + 1) + ")";
            }
        }
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(start), key + " = " + value);
        return "set " + what + " (new line " + std::to_string(start + 1) + ")";
    }

    std::string Mutate(Rng& rng, std::string& text) const {
        std::vector<std::string> lines = Lines(text);
        const std::size_t line = Pick(rng, lines.size());
        const std::string at = "line " + std::to_string(line + 1);
        switch (Pick(rng, 22)) {
            case 16:
            case 17:
            case 18:
            case 19:
            case 20:
            case 21: {  // a key of the case format to an edge value
                const std::string what = SetKey(rng, lines);
                text = Join(lines);
                return what;
            }
            case 0: {  // delete a line
                const std::string gone = lines[line];
                lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(line));
                text = Join(lines);
                return "delete " + at + " " + Shown(gone);
            }
            case 1: {  // duplicate a line
                lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(line), lines[line]);
                text = Join(lines);
                return "duplicate " + at + " " + Shown(lines[line]);
            }
            case 2:
            case 3:
            case 4: {  // a number to an extreme
                const auto numbers = Numbers(text);
                if (numbers.empty()) return "no number to change";
                const auto [start, length] = numbers[Pick(rng, numbers.size())];
                const std::string to = PickOf(rng, ExtremeNumbers);
                const std::string from = text.substr(start, length);
                text.replace(start, length, to);
                return "number at byte " + std::to_string(start) + " " + Shown(from) + " -> " + to;
            }
            case 5:
            case 6: {  // a value to another type, or another line's value
                const auto assigned = Assignments(lines);
                if (assigned.empty()) return "no assignment to change";
                const std::size_t i = assigned[Pick(rng, assigned.size())];
                std::string to;
                if (Pick(rng, 3) == 0) {
                    const SourceCase& other = cases_[Pick(rng, cases_.size())];
                    const auto otherLines = Lines(other.text);
                    const auto otherAssigned = Assignments(otherLines);
                    if (otherAssigned.empty()) return "no assignment to copy";
                    const std::string& l =
                        otherLines[otherAssigned[Pick(rng, otherAssigned.size())]];
                    to = l.substr(l.find('=') + 1);
                } else {
                    to = std::string(" ") + PickOf(rng, OtherValues);
                }
                const std::string from = lines[i];
                lines[i] = from.substr(0, from.find('=') + 1) + to;
                text = Join(lines);
                return "value of line " + std::to_string(i + 1) + " " + Shown(from) + " -> " +
                       Shown(to);
            }
            case 7: {  // swap the keys of two assignments
                const auto assigned = Assignments(lines);
                if (assigned.size() < 2) return "no keys to swap";
                const std::size_t a = assigned[Pick(rng, assigned.size())];
                const std::size_t b = assigned[Pick(rng, assigned.size())];
                const std::string ka = lines[a].substr(0, lines[a].find('='));
                const std::string kb = lines[b].substr(0, lines[b].find('='));
                lines[a] = kb + lines[a].substr(ka.size());
                lines[b] = ka + lines[b].substr(kb.size());
                text = Join(lines);
                return "swap keys of lines " + std::to_string(a + 1) + " and " +
                       std::to_string(b + 1);
            }
            case 8: {  // insert an unknown key, a table header or a known key out of place
                const std::string inserted = PickOf(rng, InsertedLines);
                lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(line), inserted);
                text = Join(lines);
                return "insert at " + at + " " + Shown(inserted);
            }
            case 9: {  // insert a line of another case
                const SourceCase& other = cases_[Pick(rng, cases_.size())];
                const auto otherLines = Lines(other.text);
                const std::string inserted = otherLines[Pick(rng, otherLines.size())];
                lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(line), inserted);
                text = Join(lines);
                return "insert at " + at + " from " + other.name + " " + Shown(inserted);
            }
            case 10: {  // move a line elsewhere
                const std::string moved = lines[line];
                lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(line));
                const std::size_t to = Pick(rng, lines.size() + 1);
                lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(to), moved);
                text = Join(lines);
                return "move " + at + " to line " + std::to_string(to + 1);
            }
            case 11: {  // truncate
                const std::size_t size = Pick(rng, text.size() + 1);
                text.resize(size);
                return "truncate to " + std::to_string(size) + " bytes";
            }
            case 12: {  // flip bits
                if (text.empty()) return "no byte to flip";
                std::string what = "flip";
                const std::size_t flips = 1 + Pick(rng, 3);
                for (std::size_t k = 0; k < flips; ++k) {
                    const std::size_t byte = Pick(rng, text.size());
                    const int bit = static_cast<int>(Pick(rng, 8));
                    text[byte] =
                        static_cast<char>(static_cast<unsigned char>(text[byte]) ^ (1u << bit));
                    what += " bit " + std::to_string(bit) + " of byte " + std::to_string(byte);
                }
                return what;
            }
            case 13: {  // bytes that are not UTF-8 (or control characters)
                const std::size_t pos = Pick(rng, text.size() + 1);
                const std::string bytes(PickOf(rng, BadBytes));
                text.insert(pos, bytes);
                return "insert " + Shown(bytes) + " at byte " + std::to_string(pos);
            }
            case 14: {  // deep nesting
                static constexpr std::array<std::size_t, 5> Depths = {8, 100, 1000, 20000, 200000};
                const std::size_t depth = PickOf(rng, Depths);
                std::string nested;
                const std::size_t form = Pick(rng, 4);
                if (form == 0) {
                    nested = "deep = " + std::string(depth, '[') + std::string(depth, ']');
                } else if (form == 1) {
                    nested = "[a";
                    for (std::size_t k = 1; k < depth; ++k) nested += ".a";
                    nested += "]";
                } else if (form == 2) {
                    nested = "deep = ";
                    for (std::size_t k = 0; k < depth; ++k) nested += "{ a = ";
                    nested += "1";
                    for (std::size_t k = 0; k < depth; ++k) nested += " }";
                } else {
                    nested = "deep = " + std::string(depth, '[');  // never closed
                }
                lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(line), nested);
                text = Join(lines);
                return "insert at " + at + " nesting " + std::to_string(depth) + " deep, form " +
                       std::to_string(form);
            }
            case 15:
            default: {  // whole-file changes
                switch (Pick(rng, 5)) {
                    case 0:
                        text.clear();
                        return "empty file";
                    case 1: {
                        std::string crlf;
                        for (const char ch : text)
                            crlf += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
                        text = crlf;
                        return "CRLF line ends";
                    }
                    case 2: {
                        const std::string value = "\"" + std::string(100000, 'x') + "\"";
                        const auto assigned = Assignments(lines);
                        if (assigned.empty()) return "no assignment for a long string";
                        const std::size_t i = assigned[Pick(rng, assigned.size())];
                        lines[i] = lines[i].substr(0, lines[i].find('=') + 1) + " " + value;
                        text = Join(lines);
                        return "value of line " + std::to_string(i + 1) +
                               " -> a 100 000 character string";
                    }
                    case 3: {
                        std::string points = "points = [";
                        const std::size_t n = 2 + Pick(rng, 5000);
                        for (std::size_t k = 0; k < n; ++k) {
                            if (k > 0) points += ", ";
                            points += "[" + std::to_string(static_cast<double>(k % 7) * 0.1) +
                                      ", " + std::to_string(static_cast<double>(k % 3) * 0.1) + "]";
                        }
                        points += "]";
                        text += "\n[[wall]]\n" + points + "\n";
                        return "append a wall of " + std::to_string(n) + " points";
                    }
                    default: {
                        text = text + "\n" + text;
                        return "the file twice";
                    }
                }
            }
        }
    }

    std::vector<SourceCase> cases_;
    std::vector<KeyDoc> keys_;
};

/// How a mutant ended.
enum class Verdict {
    Ran,         ///< exit 0: it ran to --until
    Stopped,     ///< exit 2: the simulation stopped (non-finite values, dt too small)
    Refused,     ///< exit 1 with a located message
    Unlocated,   ///< exit 1, but the message names neither FILE:LINE nor FILE: KEY
    OverMemory,  ///< it needed more than the address-space limit (bad_alloc and the like)
    Crashed,     ///< killed by a signal, or an exit status nigori does not use
    Hung,        ///< still running at the wall limit
};

inline const char* VerdictName(Verdict v) {
    switch (v) {
        case Verdict::Ran:
            return "ran";
        case Verdict::Stopped:
            return "stopped";
        case Verdict::Refused:
            return "refused";
        case Verdict::Unlocated:
            return "refused without a location";
        case Verdict::OverMemory:
            return "over the allocation limit";
        case Verdict::Crashed:
            return "crashed";
        case Verdict::Hung:
            return "hung";
    }
    return "?";
}

struct Outcome {
    Verdict verdict = Verdict::Crashed;
    int status = 0;  ///< the exit status, or 128 + signal
    double seconds = 0;
    std::string output;  ///< stdout and stderr (the first 64 kB)
};

/// The first "error: " line of output, or "".
inline std::string ErrorLine(const std::string& output) {
    const auto start = output.find("error: ");
    if (start == std::string::npos) return "";
    return output.substr(start, output.find('\n', start) - start);
}

/// Whether a refusal of mutant `path` is located: its first "error: " line names the file
/// followed by ":LINE:" or by ": KEY: " (a dotted key, e.g. "time.end" or "fluid[0].box"), or
/// names a key of the case with the file in a following "in FILE" / "case FILE".
inline bool Located(const std::string& output, const std::string& path) {
    const std::string line = ErrorLine(output);
    const auto at = line.find(path);
    if (at == std::string::npos) return false;
    std::size_t i = at + path.size();
    if (i < line.size() && line[i] == ':' && i + 1 < line.size() &&
        std::isdigit(static_cast<unsigned char>(line[i + 1])) != 0) {
        return true;  // FILE:LINE:COL
    }
    // FILE: KEY: message, or a message that names a key elsewhere on the line.
    const auto isKeyChar = [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '_' || ch == '.' ||
               ch == '[' || ch == ']';
    };
    if (line.compare(i, 2, ": ") == 0) {
        std::size_t j = i + 2;
        while (j < line.size() && isKeyChar(line[j])) ++j;
        const std::string key = line.substr(i + 2, j - i - 2);
        if (line.compare(j, 2, ": ") == 0 && !key.empty()) return true;
    }
    return false;
}

/// The wall and memory limits of a mutant's command, and the stop time of the runs.
struct RunLimits {
    double wallSeconds = 20;
    /// B. With the memory budget (run/start.cpp) this bounds the particles of a mutant that
    /// runs to some 400 000, and --max-steps its steps, so that a run fits the wall limit.
    std::uint64_t addressSpaceBytes = 1ull << 30;
    std::string until = "0.01";  ///< s, --until of the case mutants that load (~10 steps)
    /// --max-steps of the runs: the work of a mutant that runs is bounded (an output interval
    /// of 1e-7 s is valid, and asks for 100 000 steps to t = 0.01 s; so does water.viscosity =
    /// 2 through the viscous time step limit).
    std::string maxSteps = "20";
};

/// A running child.
struct Child {
    pid_t pid = 0;
    std::chrono::steady_clock::time_point started;
    fs::path log;
};

/// Starts args (args[0] the program) in its own process group under the limits, with one
/// OpenMP thread; stdout and stderr into log.
inline Child StartProcess(std::vector<std::string> args, const fs::path& log,
                          const RunLimits& limits) {
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env = {"OMP_WAIT_POLICY=PASSIVE", "OMP_NUM_THREADS=1",
                                    "PATH=/usr/bin:/bin", "LC_ALL=C"};
    std::vector<char*> envp;
    for (std::string& e : env) envp.push_back(e.data());
    envp.push_back(nullptr);
    const std::string logPath = log.string();
    Child c;
    c.log = log;
    c.started = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::setpgid(0, 0);
        const rlimit as{static_cast<rlim_t>(limits.addressSpaceBytes),
                        static_cast<rlim_t>(limits.addressSpaceBytes)};
        ::setrlimit(RLIMIT_AS, &as);
        const rlimit core{0, 0};
        ::setrlimit(RLIMIT_CORE, &core);
        const int in = ::open("/dev/null", O_RDONLY);
        const int fd = ::open(logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (in < 0 || fd < 0) ::_exit(126);
        ::dup2(in, 0);
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::execve(argv[0], argv.data(), envp.data());
        ::_exit(127);
    }
    c.pid = pid;
    return c;
}

/// The command of a case mutant: `nigori run MUTANT -o OUT --until T --max-steps N -q
/// --threads 1`.
inline std::vector<std::string> RunArgs(const std::string& nigori, const fs::path& mutant,
                                        const fs::path& out, const RunLimits& limits) {
    return {nigori,       "run",         mutant.string(), "-o", out.string(), "--until",
            limits.until, "--max-steps", limits.maxSteps, "-q", "--threads",  "1"};
}

inline std::string ReadHead(const fs::path& path, std::size_t limit = 65536) {
    std::ifstream in(path, std::ios::binary);
    std::string text(limit, '\0');
    in.read(text.data(), static_cast<std::streamsize>(limit));
    text.resize(static_cast<std::size_t>(in.gcount()));
    return text;
}

/// The verdict of a child that ended with wait status `status`; `located` tells whether a
/// refusal's message is located.
inline Outcome Judge(int status, const std::string& output, bool located) {
    Outcome o;
    o.output = output;
    const bool memory = output.find("bad_alloc") != std::string::npos ||
                        output.find("Cannot allocate memory") != std::string::npos ||
                        output.find("out of memory") != std::string::npos;
    if (WIFSIGNALED(status)) {
        o.status = 128 + WTERMSIG(status);
        o.verdict = memory ? Verdict::OverMemory : Verdict::Crashed;
        return o;
    }
    o.status = WEXITSTATUS(status);
    switch (o.status) {
        case 0:
            o.verdict = Verdict::Ran;
            break;
        case 2:
            o.verdict = Verdict::Stopped;
            break;
        case 1:
            o.verdict = memory    ? Verdict::OverMemory
                        : located ? Verdict::Refused
                                  : Verdict::Unlocated;
            break;
        default:
            o.verdict = memory ? Verdict::OverMemory : Verdict::Crashed;
    }
    return o;
}

struct FuzzFailure {
    std::uint64_t index = 0;
    std::string description;
    Outcome outcome;
    fs::path kept;  ///< the mutant, kept for reproduction
};

struct FuzzSummary {
    std::size_t tried = 0;
    std::array<std::size_t, 7> counts{};  ///< by Verdict
    std::vector<FuzzFailure> failures;    ///< every mutant whose verdict breaks the property
    double seconds = 0;

    std::size_t Count(Verdict v) const { return counts[static_cast<std::size_t>(v)]; }

    /// "tried N: refused cleanly N, ran N (of which stopped N), crashed N, hung N, over the
    /// allocation limit N, refused without a location N (T s)".
    std::string Table() const {
        std::ostringstream s;
        s << "tried " << tried << ": refused cleanly " << Count(Verdict::Refused) << ", ran "
          << Count(Verdict::Ran) + Count(Verdict::Stopped) << " (of which stopped "
          << Count(Verdict::Stopped) << "), crashed " << Count(Verdict::Crashed) << ", hung "
          << Count(Verdict::Hung) << ", over the allocation limit " << Count(Verdict::OverMemory)
          << ", refused without a location " << Count(Verdict::Unlocated) << " (" << seconds
          << " s)";
        return s.str();
    }
};

inline bool Breaks(Verdict v) {
    return v != Verdict::Ran && v != Verdict::Stopped && v != Verdict::Refused;
}

/// One mutant and the command that tries it.
struct FuzzJob {
    std::string bytes;        ///< the mutant file
    std::string extension;    ///< of its name, e.g. ".toml"
    std::string description;  ///< how it was made
    /// The command, given the mutant's path and an output directory that does not exist (it
    /// may make it, e.g. a run directory for a resume).
    std::function<std::vector<std::string>(const fs::path& mutant, const fs::path& out)> args;
    /// Whether a refusal's output locates it, given the mutant's path and the output directory.
    std::function<bool(const std::string& output, const fs::path& mutant, const fs::path& out)>
        located;
};

/// Runs jobs [first, first + count) of makeJob, `parallel` at a time, in workDir; the mutants
/// that break the property are copied to keepDir as <keepPrefix><index><extension>. With a
/// journal, one line per job: index, verdict, exit status, seconds, the error line.
inline FuzzSummary RunFuzz(const std::function<FuzzJob(std::uint64_t)>& makeJob,
                           std::uint64_t first, std::uint64_t count, int parallel,
                           const fs::path& workDir, const fs::path& keepDir,
                           const std::string& keepPrefix, const RunLimits& limits = {},
                           std::ostream* journal = nullptr) {
    const auto t0 = std::chrono::steady_clock::now();
    FuzzSummary summary;
    struct Slot {
        Child child;
        std::uint64_t index = 0;
        FuzzJob job;
        fs::path mutant, out;
    };
    std::vector<Slot> running;
    std::uint64_t next = first;
    const auto finish = [&](Slot& s, Outcome o) {
        o.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - s.child.started)
                .count();
        ++summary.tried;
        ++summary.counts[static_cast<std::size_t>(o.verdict)];
        if (journal != nullptr) {
            *journal << s.index << '\t' << VerdictName(o.verdict) << '\t' << o.status << '\t'
                     << o.seconds << '\t' << ErrorLine(o.output) << '\n'
                     << std::flush;
        }
        std::error_code ec;
        if (Breaks(o.verdict)) {
            fs::create_directories(keepDir, ec);
            const fs::path kept =
                keepDir / (keepPrefix + std::to_string(s.index) + s.job.extension);
            fs::copy_file(s.mutant, kept, fs::copy_options::overwrite_existing, ec);
            summary.failures.push_back({s.index, s.job.description, o, kept});
        }
        fs::remove_all(s.out, ec);
        fs::remove(s.mutant, ec);
        fs::remove(s.child.log, ec);
    };
    while (next < first + count || !running.empty()) {
        while (next < first + count && static_cast<int>(running.size()) < parallel) {
            Slot s;
            s.index = next;
            s.job = makeJob(next);
            const std::string stem = "mutant_" + std::to_string(next);
            s.mutant = workDir / (stem + s.job.extension);
            s.out = workDir / (stem + "_out");
            {
                std::ofstream f(s.mutant, std::ios::binary | std::ios::trunc);
                f << s.job.bytes;
            }
            s.job.bytes.clear();
            s.child = StartProcess(s.job.args(s.mutant, s.out), workDir / (stem + ".log"), limits);
            running.push_back(std::move(s));
            ++next;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        for (auto it = running.begin(); it != running.end();) {
            int status = 0;
            const pid_t done = ::waitpid(it->child.pid, &status, WNOHANG);
            if (done == it->child.pid) {
                const std::string output = ReadHead(it->child.log);
                finish(*it, Judge(status, output, it->job.located(output, it->mutant, it->out)));
                it = running.erase(it);
                continue;
            }
            const double age =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - it->child.started)
                    .count();
            if (age > limits.wallSeconds) {
                ::kill(-it->child.pid, SIGKILL);
                ::waitpid(it->child.pid, &status, 0);
                Outcome o;
                o.verdict = Verdict::Hung;
                o.status = 137;
                o.output = ReadHead(it->child.log);
                finish(*it, o);
                it = running.erase(it);
                continue;
            }
            ++it;
        }
    }
    summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return summary;
}

/// The case-file fuzzer: mutants [first, first + count) of seed, each run by
/// `nigori run MUTANT -o OUT --until T` (RunArgs); a refusal must be Located.
inline FuzzSummary RunCaseFuzz(const CaseMutator& mutator, std::uint64_t seed, std::uint64_t first,
                               std::uint64_t count, int parallel, const std::string& nigori,
                               const fs::path& workDir, const fs::path& keepDir,
                               const RunLimits& limits = {}, std::ostream* journal = nullptr) {
    const auto makeJob = [&](std::uint64_t index) {
        Mutant m = mutator.Make(seed, index);
        FuzzJob job;
        job.bytes = std::move(m.text);
        job.extension = ".toml";
        job.description = std::move(m.description);
        job.args = [&nigori, &limits](const fs::path& mutant, const fs::path& out) {
            return RunArgs(nigori, mutant, out, limits);
        };
        job.located = [](const std::string& output, const fs::path& mutant, const fs::path&) {
            return Located(output, mutant.string());
        };
        return job;
    };
    return RunFuzz(makeJob, first, count, parallel, workDir, keepDir,
                   "case_seed" + std::to_string(seed) + "_mutant", limits, journal);
}

/// One failure for a test message: how to make the mutant again and what it did.
inline std::string Describe(const FuzzFailure& f, std::uint64_t seed) {
    std::ostringstream s;
    s << "mutant " << f.index << " of seed " << seed << " (" << VerdictName(f.outcome.verdict)
      << ", status " << f.outcome.status << ", " << f.outcome.seconds << " s): " << f.description
      << "\n  kept as " << f.kept.string() << "\n  output: " << f.outcome.output.substr(0, 1500)
      << "\n";
    return s.str();
}

}  // namespace nigori::fuzz

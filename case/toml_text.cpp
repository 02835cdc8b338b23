#include "case/toml_text.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "case/case_loader.h"

namespace nigori::casetext {

namespace {

/// Length of the valid UTF-8 sequence at s[i], or 0 if none starts there (RFC 3629: no
/// overlong forms, no surrogates, nothing above U+10FFFF).
std::size_t Utf8SequenceAt(const std::string& s, std::size_t i) {
    const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char c = b(i);
    if (c < 0x80) return 1;
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) {
        n = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        if (c == 0xE0) lo = 0xA0;
        if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        if (c == 0xF0) lo = 0x90;
        if (c == 0xF4) hi = 0x8F;
    } else {
        return 0;
    }
    if (i + n > s.size()) return 0;
    if (b(i + 1) < lo || b(i + 1) > hi) return 0;
    for (std::size_t k = 2; k < n; ++k)
        if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
    return n;
}

}  // namespace

std::string EscapeInvalidUtf8(const std::string& s, bool& ok) {
    std::string out;
    ok = true;
    for (std::size_t i = 0; i < s.size();) {
        const std::size_t n = Utf8SequenceAt(s, i);
        if (n == 0) {
            ok = false;
            out += fmt::format("\\x{:02X}", static_cast<unsigned char>(s[i]));
            ++i;
        } else {
            out.append(s, i, n);
            i += n;
        }
    }
    return out;
}

void CheckNesting(const std::string& text, const std::string& source) {
    int depth = 0, dots = 0, line = 1, column = 0;
    enum class In { Code, Basic, Literal, MultiBasic, MultiLiteral, Comment } in = In::Code;
    const auto starts = [&](std::size_t i, const char* what) {
        return text.compare(i, 3, what) == 0;
    };
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char ch = text[i];
        ++column;
        if (ch == '\n') {
            ++line;
            column = 0;
            dots = 0;
            if (in == In::Comment || in == In::Basic || in == In::Literal) in = In::Code;
            continue;
        }
        switch (in) {
            case In::Comment:
                continue;
            case In::Basic:
                if (ch == '\\')
                    ++i;
                else if (ch == '"')
                    in = In::Code;
                continue;
            case In::Literal:
                if (ch == '\'') in = In::Code;
                continue;
            case In::MultiBasic:
                if (ch == '\\')
                    ++i;
                else if (starts(i, "\"\"\""))
                    in = In::Code, i += 2;
                continue;
            case In::MultiLiteral:
                if (starts(i, "\'\'\'")) in = In::Code, i += 2;
                continue;
            case In::Code:
                break;
        }
        if (ch == '#')
            in = In::Comment;
        else if (starts(i, "\"\"\""))
            in = In::MultiBasic, i += 2;
        else if (starts(i, "\'\'\'"))
            in = In::MultiLiteral, i += 2;
        else if (ch == '"')
            in = In::Basic;
        else if (ch == '\'')
            in = In::Literal;
        else if (ch == '[' || ch == '{')
            ++depth;
        else if (ch == ']' || ch == '}')
            depth = std::max(0, depth - 1);
        else if (ch == '.' && !(i > 0 && std::isdigit(static_cast<unsigned char>(text[i - 1]))))
            ++dots;
        if (depth + dots > MaxNesting) {
            throw CaseError(source, line, column, "",
                            fmt::format("nested more than {} levels deep (arrays, inline tables "
                                        "and dotted names); a case needs a handful",
                                        MaxNesting));
        }
    }
}

}  // namespace nigori::casetext

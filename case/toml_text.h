#pragma once
/// Checks of a case's raw text before the TOML parser sees it (issue 15 items 10 and 11):
/// UTF-8 validity and nesting depth.
#include <string>

namespace nigori::casetext {

/// Deepest nesting a case may use: arrays, inline tables and dotted names together.
constexpr int MaxNesting = 64;

/// s with every byte that is not part of valid UTF-8 (RFC 3629) written as \xNN; ok tells
/// whether all of s was valid.
std::string EscapeInvalidUtf8(const std::string& s, bool& ok);

/// Throws CaseError (source, line, column) if text is nested deeper than MaxNesting
/// (brackets, braces, or dots in a name; strings and comments skipped): toml++ recurses per
/// level, and a header 50 000 levels deep overflowed the stack.
void CheckNesting(const std::string& text, const std::string& source);

}  // namespace nigori::casetext

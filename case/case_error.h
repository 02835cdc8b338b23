#pragma once
/// The one error type of the case loader: a bad case file or override, with its location.
#include <stdexcept>
#include <string>

namespace nigori {

/// A case that cannot be loaded. Thrown only by nigori_case and caught by the tools' main(), so
/// nothing runs with a bad case. what() is "FILE:LINE:COL: KEY: message"; the line and column
/// are left out when unknown (0) and the key when empty.
struct CaseError : std::runtime_error {
    std::string file;     ///< the case file, or "--set KEY=VALUE" for an error in an override
    int line = 0;         ///< 1-based line in file; 0 when unknown
    int column = 0;       ///< 1-based column in file; 0 when unknown
    std::string key;      ///< full dotted key, e.g. "probe[1].position"; empty if none applies
    std::string message;  ///< what is wrong, without the location

    CaseError(std::string file_, int line_, int column_, std::string key_, std::string message_)
        : std::runtime_error(Format(file_, line_, column_, key_, message_)),
          file(std::move(file_)),
          line(line_),
          column(column_),
          key(std::move(key_)),
          message(std::move(message_)) {}

    /// The text of what(): "FILE:LINE:COL: KEY: message".
    static std::string Format(const std::string& file, int line, int column, const std::string& key,
                              const std::string& message) {
        // Appended piece by piece: "literal" + std::string&& trips GCC 12's -Wrestrict.
        std::string text = file;
        if (line > 0) {
            text += ':';
            text += std::to_string(line);
            text += ':';
            text += std::to_string(column);
        }
        if (!key.empty()) {
            text += ": ";
            text += key;
        }
        text += ": ";
        text += message;
        return text;
    }
};

}  // namespace nigori

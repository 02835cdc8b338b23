#pragma once
/// CLI11 checks of numeric options that say what they expect (CLI11's own range checks let
/// NaN through and print DBL_MAX in full).
#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <string>

namespace nigori {

/// The whole text is a number v with ok(v), else "expected <what>, got '<text>'".
inline CLI::Validator NumberCheck(std::function<bool(double)> ok, const std::string& what,
                                  const std::string& name) {
    return CLI::Validator(
        [ok = std::move(ok), what](std::string& text) -> std::string {
            std::size_t used = 0;
            double v = 0;
            try {
                v = std::stod(text, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != text.size() || !ok(v))
                return "expected " + what + ", got '" + text + "'";
            return "";
        },
        name);
}

/// A positive, finite number.
inline CLI::Validator PositiveFinite() {
    return NumberCheck([](double v) { return v > 0 && std::isfinite(v); },
                       "a positive finite number", "> 0");
}

}  // namespace nigori

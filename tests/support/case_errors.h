#pragma once
/// Helpers of the case-file tests: the message a case text is refused with, and a substring
/// check that shows both strings when it fails.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "case/case_error.h"
#include "case/case_loader.h"

namespace nigori::testing {

/// The message of the CaseError that loading text (as file `name`) throws; "" if it loads.
inline std::string CaseErrorOf(const std::string& text, const std::string& name,
                               const std::vector<std::string>& sets = {}) {
    try {
        LoadCaseString(text, name, sets);
    } catch (const CaseError& e) {
        return e.what();
    }
    return "";
}

inline ::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
    if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "\"" << text << "\" does not contain \"" << part << "\"";
}

}  // namespace nigori::testing

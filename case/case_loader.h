#pragma once
/// Loading case files (TOML, schema_version = 1) into a Case, strictly: every key in the file
/// must be known, typed and valid, or a CaseError names file:line:column and the key.
/// The format is documented in cases/README.md.
#include <string>
#include <vector>

#include "case/case.h"
#include "case/case_error.h"

namespace nigori {

/// Parses and validates the case file at path. overrides are "KEY=VALUE" strings (as given to
/// --set, e.g. "time.end=2", "fluid.0.density=1020") applied before validation, so the same
/// checks apply to them. Throws CaseError.
Case LoadCaseFile(const std::string& path, const std::vector<std::string>& overrides = {});

/// As LoadCaseFile, for case text already in memory; sourceName names it in errors and gives
/// the default case name (its file stem).
Case LoadCaseString(const std::string& text, const std::string& sourceName,
                    const std::vector<std::string>& overrides = {});

/// Canonical TOML of a case: every key, defaults filled in. Loading it again gives the same Case
/// and the same text.
std::string ResolvedToml(const Case& c);

/// Documentation of one case key.
struct KeyDoc {
    std::string path;          ///< e.g. "time.cfl", "fluid[].box"
    std::string type;          ///< TOML type, e.g. "real", "[x, y]"
    std::string unit;          ///< SI unit, empty if dimensionless
    std::string defaultValue;  ///< default in TOML syntax, or a phrase ("required")
    std::string allowed;       ///< allowed values or range
    std::string description;
    /// Shapes the particle set (geometry, spacing, particle count): fixed for a resume or a
    /// branch from a checkpoint.
    bool describesState = false;
};

/// Every key of the case format, in the order of ResolvedToml.
std::vector<KeyDoc> CaseKeys();

/// One value of a case as ResolvedToml writes it.
struct CaseValue {
    std::string path;   ///< value path, e.g. "time.cfl", "probe[1].position"
    std::string value;  ///< TOML text; "" where the key is unset
    std::string unit;   ///< SI unit, empty if dimensionless
    std::string description;
    bool describesState = false;  ///< see KeyDoc::describesState
};

/// Every value of c (each key of each [[...]] block), in ResolvedToml order.
std::vector<CaseValue> CaseValues(const Case& c);

/// One value that differs between two cases.
struct KeyChange {
    std::string path;    ///< value path, e.g. "time.cfl", "fluid[0].box"; a whole block: "wall[1]"
    std::string before;  ///< the value in TOML syntax; "" where unset or the block is absent
    std::string after;
    bool describesState = false;  ///< see KeyDoc::describesState
};

/// Every key whose resolved value (as ResolvedToml writes it) differs between before and
/// after, in ResolvedToml order; a block present in only one case is one change named by the
/// block ("probe[2]").
std::vector<KeyChange> DiffCases(const Case& before, const Case& after);

}  // namespace nigori

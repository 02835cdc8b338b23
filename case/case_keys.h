#pragma once
/// The key registry of the case format (internal to nigori_case): one definition per key, read
/// by the parser, by ResolvedToml and by CaseKeys, so the three cannot drift apart. The keys are
/// defined one table a file in case/keys/ (keys/tables.h), put together in case_keys.cpp.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "case/case.h"

namespace nigori::casekeys {

/// TOML shape of a key's value. The order matches the alternatives of KeyValue.
enum class KeyType {
    Boolean,  ///< true / false
    Integer,  ///< TOML integer
    Real,     ///< TOML float; an integer is accepted too
    String,   ///< TOML string (also enums: see KeyDef::choices)
    Vec2,     ///< [x, y]
    Box,      ///< [x0, y0, x1, y1]
    Points,   ///< [[x, y], [x, y], ...]
    /// [a, b], each a number or a formula string (stored as the formula's text; a number as its
    /// shortest round-trip text)
    Formulas2,
    /// A number or a formula string: the value is a Real or a std::string (no alternative of
    /// its own)
    Formula
};

using Box = std::array<Real, 4>;
using Formulas = std::array<std::string, 2>;
using KeyValue =
    std::variant<bool, std::int64_t, Real, std::string, Vec2, Box, std::vector<Vec2>, Formulas>;

/// One side of a numeric range.
struct Bound {
    bool active = false;
    double value = 0;
    bool inclusive = true;
};

/// Allowed numeric range of an Integer or Real key.
struct Range {
    Bound lower;
    Bound upper;
};

/// Path of a value inside a case: the key definition plus the block index for [[...]] keys.
/// Written "time.cfl", "probe[1].position".
std::string ValuePath(const std::string& table, bool inBlock, std::size_t index,
                      const std::string& key);

/// What the loader offers the registry's cross-key rules.
class KeyContext {
  public:
    virtual ~KeyContext() = default;
    /// Whether the value at path (e.g. "probe[1].name") was given in the file or an override.
    virtual bool Given(const std::string& path) const = 0;
    /// Throws a CaseError located where path was given (or at its block, or the file).
    [[noreturn]] virtual void Fail(const std::string& path, const std::string& message) const = 0;
};

/// Definition of one key.
struct KeyDef {
    std::string table;     ///< "" at top level, else the [table] or [[block]] name
    bool inBlock = false;  ///< key of an array of tables ([[fluid]], [[wall]], [[probe]])
    std::string key;       ///< name inside its table
    KeyType type = KeyType::Real;
    std::string unit;                  ///< SI unit; empty if dimensionless
    std::string description;           ///< one line for the docs; the one full text of the key
    std::string defaultText;           ///< docs default when it is not the value of a default Case
    std::vector<std::string> choices;  ///< allowed strings of an enum key
    Range range;                       ///< allowed range of a numeric key
    std::string allowedText;           ///< rules beyond choices and range, for the docs
    bool required = false;             ///< the key must be given
    std::string requiredHint;          ///< appended to the "missing" message of a required key
    std::string unsetNote;             ///< comment written by ResolvedToml when get() gives nothing
    /// The key shapes the particle set (geometry, spacing, particle count): what the particle
    /// builder and the Simulation constructor read. A resume or branch from a checkpoint may
    /// not change it. Keys() sets it for every key of StateTables(); set it in the definition
    /// for a key elsewhere (e.g. an initial-state key of another table).
    bool describesState = false;
    /// A key of a state table that does not shape the particle set (e.g. wall[].slip): it may
    /// change in a resume or branch.
    bool outsideState = false;
    /// Further validation with the case read so far; returns "" if fine, else the message.
    std::function<std::string(const Case&, std::size_t, const KeyValue&)> check;
    /// Stores a valid value into the case (block index for [[...]] keys).
    std::function<void(Case&, std::size_t, const KeyValue&)> set;
    /// The value to write in the resolved output; nullopt to leave the key out.
    std::function<std::optional<KeyValue>(const Case&, std::size_t)> get;

    /// Documentation path: "time.cfl", "fluid[].box", "name".
    std::string Path() const;
};

/// Definition of an array of tables ([[fluid]], [[wall]], [[probe]]).
struct BlockDef {
    std::string table;  ///< "fluid"
    std::function<std::size_t(const Case&)> count;
    std::function<void(Case&)> append;
    /// Fills defaults that depend on other keys and checks rules across the block's keys.
    std::function<void(Case&, std::size_t, const KeyContext&)> finish;
};

/// All keys, in the order of the resolved output (top level, tables, then blocks).
const std::vector<KeyDef>& Keys();
/// Tables whose keys describe the state ([particles], [domain], [[fluid]], [[wall]]).
const std::vector<std::string>& StateTables();
/// All blocks, in output order.
const std::vector<BlockDef>& Blocks();
/// Rules across tables, applied after every key and block is read.
void FinishCase(Case& c, const KeyContext& ctx);
/// Canonical text of a value in TOML syntax (numbers round-trip exactly).
std::string FormatValue(const KeyValue& v);
/// Text of a number in TOML float syntax, shortest form that reads back exactly.
std::string FormatReal(Real v);
/// Text of the allowed values of a key: choices, range and further rules.
std::string AllowedText(const KeyDef& d);
/// Whether v lies in r.
bool InRange(double v, const Range& r);
/// Text of a range: "> 0", "[1, 2]", "(0, 0.5]".
std::string RangeText(const Range& r);

}  // namespace nigori::casekeys

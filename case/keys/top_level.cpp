/// The top-level keys of a case: schema_version and name.
#include <fmt/format.h>

#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

namespace {

KeyDef SchemaVersion() {
    KeyDef schema =
        Base("schema_version", KeyType::Integer, "", "version of the case format; must be 1");
    schema.required = true;
    schema.requiredHint = "add `schema_version = 1` as the first line of the case file";
    schema.defaultText = "required";
    schema.allowedText = std::string("1");  // a 1-char assign trips GCC 12's -Wrestrict
    schema.check = [](const Case&, std::size_t, const KeyValue& v) -> std::string {
        const auto version = std::get<std::int64_t>(v);
        if (version == 1) {
            return "";
        }
        return fmt::format(
            "schema_version {} is not supported; this nigori reads schema_version = 1", version);
    };
    schema.set = [](Case&, std::size_t, const KeyValue&) {};
    schema.get = [](const Case&, std::size_t) -> std::optional<KeyValue> {
        return Some<std::int64_t>(1);
    };
    return schema;
}

KeyDef Name() {
    KeyDef name = Text("name", "case name, used in messages and outputs", NIGORI_FIELD(c.name));
    name.defaultText = "file stem of the case file (\"case\" without one)";
    name.allowedText = "not empty";
    name.check = [](const Case&, std::size_t, const KeyValue& v) -> std::string {
        return std::get<std::string>(v).empty() ? "must not be empty" : "";
    };
    name.get = [](const Case& c, std::size_t) -> std::optional<KeyValue> {
        return Some<std::string>(c.name.empty() ? std::string("case") : c.name);
    };
    return name;
}

}  // namespace

void AddTopLevelKeys(std::vector<KeyDef>& keys) {
    keys.push_back(SchemaVersion());
    keys.push_back(Name());
}

}  // namespace nigori::casekeys

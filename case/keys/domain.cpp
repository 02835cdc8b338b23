/// [domain]: the bounds of the computation (a state table: see StateTables()); automatic
/// unless both corners are given.
#include <fmt/format.h>

#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

namespace {

/// domain.lower (lower) or domain.upper.
KeyDef Corner(bool lower) {
    KeyDef corner = Base(lower ? "domain.lower" : "domain.upper", KeyType::Vec2, "m",
                         lower ? "lower-left corner of the domain; fluid leaving it is removed"
                               : "upper-right corner of the domain");
    corner.defaultText = "automatic (from the geometry)";
    corner.allowedText = lower ? "give with domain.upper" : "> domain.lower in x and y";
    corner.unsetNote = "not given, so the domain is derived from the geometry";
    corner.set = [lower](Case& c, std::size_t, const KeyValue& v) {
        c.sim.domain.automatic = false;
        (lower ? c.sim.domain.lower : c.sim.domain.upper) = std::get<Vec2>(v);
    };
    corner.get = [lower](const Case& c, std::size_t) -> std::optional<KeyValue> {
        if (c.sim.domain.automatic) {
            return std::nullopt;
        }
        return Some<Vec2>(lower ? c.sim.domain.lower : c.sim.domain.upper);
    };
    return corner;
}

}  // namespace

void AddDomainKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Corner(true));
    keys.push_back(Corner(false));
}

void FinishDomain(const Case& c, const KeyContext& ctx) {
    const bool lower = ctx.Given("domain.lower");
    const bool upper = ctx.Given("domain.upper");
    if (lower != upper) {
        ctx.Fail(lower ? "domain.lower" : "domain.upper",
                 fmt::format("domain.{} must be given too (or neither, for an automatic domain)",
                             lower ? "upper" : "lower"));
    }
    if (lower && !(c.sim.domain.upper.x() > c.sim.domain.lower.x() &&
                   c.sim.domain.upper.y() > c.sim.domain.lower.y())) {
        ctx.Fail("domain.upper",
                 fmt::format("{} must exceed domain.lower {} in x and y",
                             Vec2Text(c.sim.domain.upper), Vec2Text(c.sim.domain.lower)));
    }
}

}  // namespace nigori::casekeys

/// [[outlet]]: segments through which fluid leaves the domain (issue 17 item 4).
#include <fmt/format.h>

#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

void AddOutletBlockKeys(std::vector<KeyDef>& keys) {
    KeyDef name =
        Text("outlet[].name", "label used in messages", NIGORI_FIELD(c.sim.outlets[i].name));
    name.defaultText = "\"outlet<index>\" (index from 0)";  // OutletBlockDef().finish
    keys.push_back(name);
    KeyDef points = Base("outlet[].points", KeyType::Points, "m",
                         "the outlet segment [a, b], walked with the fluid on its left (as a "
                         "wall): fluid that passes it to the right, within its span, is removed "
                         "and the sediment it carries booked as carried out");
    points.required = true;
    points.defaultText = "required";
    points.allowedText = "exactly 2 distinct points";
    points.check = [](const Case&, std::size_t, const KeyValue& v) -> std::string {
        const auto& p = std::get<std::vector<Vec2>>(v);
        if (p.size() != 2) return fmt::format("needs exactly 2 points, got {}", p.size());
        if (p[0] == p[1]) return fmt::format("both points are {}", Vec2Text(p[0]));
        return "";
    };
    points.set = [](Case& c, std::size_t i, const KeyValue& v) {
        const auto& p = std::get<std::vector<Vec2>>(v);
        c.sim.outlets[i].a = p[0];
        c.sim.outlets[i].b = p[1];
    };
    points.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        return Some<std::vector<Vec2>>(std::vector<Vec2>{c.sim.outlets[i].a, c.sim.outlets[i].b});
    };
    keys.push_back(points);
}

BlockDef OutletBlockDef() {
    BlockDef outlet;
    outlet.table = "outlet";
    outlet.count = [](const Case& c) { return c.sim.outlets.size(); };
    outlet.append = [](Case& c) { c.sim.outlets.emplace_back(); };
    outlet.finish = [](Case& c, std::size_t i, const KeyContext& ctx) {
        if (!ctx.Given(ValuePath("outlet", true, i, "name")))
            c.sim.outlets[i].name = fmt::format("outlet{}", i);
    };
    return outlet;
}

}  // namespace nigori::casekeys

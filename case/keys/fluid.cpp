/// [[fluid]]: rectangles filled with fluid particles (a state table: see StateTables()).
#include <fmt/format.h>

#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

namespace {

/// fluid[].box: [x0, y0, x1, y1], stored as the block's lower and upper corners.
KeyDef BoxKey() {
    KeyDef box = Base("fluid[].box", KeyType::Box, "m",
                      "rectangle filled with fluid particles: lower-left and upper-right corner");
    box.required = true;
    box.defaultText = "required";
    box.allowedText = "x1 > x0, y1 > y0";
    box.check = [](const Case&, std::size_t, const KeyValue& v) -> std::string {
        const auto& b = std::get<Box>(v);
        if (b[2] > b[0] && b[3] > b[1]) {
            return "";
        }
        return "needs x1 > x0 and y1 > y0 in [x0, y0, x1, y1]";
    };
    box.set = [](Case& c, std::size_t i, const KeyValue& v) {
        const auto& b = std::get<Box>(v);
        c.sim.fluidBlocks[i].lower = Vec2(b[0], b[1]);
        c.sim.fluidBlocks[i].upper = Vec2(b[2], b[3]);
    };
    box.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        const auto& f = c.sim.fluidBlocks[i];
        return Some<Box>(Box{f.lower.x(), f.lower.y(), f.upper.x(), f.upper.y()});
    };
    return box;
}

}  // namespace

void AddFluidBlockKeys(std::vector<KeyDef>& keys) {
    KeyDef name = Text("fluid[].name", "label used in messages and outputs",
                       NIGORI_FIELD(c.sim.fluidBlocks[i].name));
    name.defaultText = "\"fluid<index>\" (index from 0)";  // FluidBlockDef().finish
    keys.push_back(name);

    keys.push_back(BoxKey());

    KeyDef density = Number("fluid[].density", "kg/m^3", GreaterThan(0),
                            "initial density of the block's particles",
                            NIGORI_FIELD(c.sim.fluidBlocks[i].density));
    density.defaultText = "water.density";
    density.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        const Real rho = c.sim.fluidBlocks[i].density;
        return Some<Real>(rho > 0 ? rho : c.sim.fluid.rho0);
    };
    keys.push_back(density);

    keys.push_back(Number("fluid[].concentration", "", Interval(0, true, 1, false),
                          "initial sediment volume fraction C; the particle density becomes "
                          "density + (sediment.rho_s - water.density) C",
                          NIGORI_FIELD(c.sim.fluidBlocks[i].concentration)));
    keys.push_back(Integer("fluid[].limit", AtLeast(0),
                           "at most this many particles, taken row by row from the bottom (each "
                           "row from the left), so the block holds limit d0^2 of fluid; 0: all",
                           NIGORI_FIELD(c.sim.fluidBlocks[i].limit)));
}

BlockDef FluidBlockDef() {
    BlockDef fluid;
    fluid.table = "fluid";
    fluid.count = [](const Case& c) { return c.sim.fluidBlocks.size() - c.generated.fluid; };
    fluid.append = [](Case& c) { c.sim.fluidBlocks.emplace_back(); };
    fluid.finish = [](Case& c, std::size_t i, const KeyContext& ctx) {
        FluidBlock& f = c.sim.fluidBlocks[i];
        if (!ctx.Given(ValuePath("fluid", true, i, "name"))) {
            f.name = fmt::format("fluid{}", i);
        }
        if (!ctx.Given(ValuePath("fluid", true, i, "density"))) {
            f.density = c.sim.fluid.rho0;
        }
    };
    return fluid;
}

void FinishFluidBlocks(const Case& c, const KeyContext& ctx) {
    if (c.sim.fluidBlocks.empty()) {
        ctx.Fail("fluid", "at least one [[fluid]] block (or a [slope_tank]) is required");
    }
}

}  // namespace nigori::casekeys

#include "render/colormap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace nigori::render {

namespace {
#include "render/colormap_tables.inc"
}  // namespace

Colormap::Colormap(std::string n, const float (&data)[Size][3]) : name(std::move(n)) {
    for (int k = 0; k < Size; ++k) table[k] = {data[k][0], data[k][1], data[k][2]};
}

const Colormap& Colormap::Get(const std::string& name) {
    static const std::vector<Colormap> maps = {
        Colormap("viridis", ViridisTable), Colormap("magma", MagmaTable),
        Colormap("inferno", InfernoTable), Colormap("plasma", PlasmaTable),
        Colormap("cividis", CividisTable)};
    for (const Colormap& m : maps)
        if (m.name == name) return m;
    std::string known;
    for (const std::string& n : Names()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown colour map '" + name + "'; known: " + known);
}

std::vector<std::string> Colormap::Names() {
    return {"viridis", "magma", "inferno", "plasma", "cividis"};
}

Rgba8 Colormap::At(double t) const {
    const double s = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * (Size - 1);
    const int k = std::min(static_cast<int>(s), Size - 2);
    const double f = s - k;
    const auto channel = [&](int c) {
        const double v = table[k][c] + f * (table[k + 1][c] - table[k][c]);
        return static_cast<std::uint8_t>(std::lround(255 * v));
    };
    return {channel(0), channel(1), channel(2), 255};
}

}  // namespace nigori::render

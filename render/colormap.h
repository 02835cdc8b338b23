#pragma once
/// Perceptual colour maps by name (matplotlib's tables: viridis, magma, inferno, plasma,
/// cividis; see tools/gen-colormaps).
#include <array>
#include <string>
#include <vector>

#include "render/image.h"

namespace nigori::render {

class Colormap {
  public:
    static constexpr int Size = 256;  ///< entries per table
    using Table = std::array<std::array<float, 3>, Size>;

    /// The map called name. Throws std::invalid_argument naming the known maps otherwise.
    static const Colormap& Get(const std::string& name);
    /// Known names, default ("viridis") first.
    static std::vector<std::string> Names();

    const std::string& Name() const { return name; }
    /// RGB in [0, 1] of each entry, from the low end (t = 0) to the high end (t = 1).
    const Table& Entries() const { return table; }
    /// Colour at t in [0, 1] (clamped), linear between entries: entry k sits at t = k / 255
    /// (what a linearly filtered 1-D texture with texel centres there gives).
    Rgba8 At(double t) const;

  private:
    Colormap(std::string n, const float (&data)[Size][3]);
    std::string name;
    Table table{};
};

}  // namespace nigori::render

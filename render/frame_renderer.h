#pragma once
/// Frames of a particle field for papers and movies: the field on the fluid particles through
/// a perceptual colour map (as particle discs, or Shepard-interpolated with the SPH kernel into
/// a smooth field), walls and bed in grey, the deposited layer as a band on the bed, and the
/// decorations: a colour bar with ticks, the field's name and unit, the simulated time and a
/// length scale in metres. Several times can be stacked into one figure with one colour bar.
///
/// Rendering is headless (OSMesa, gl_canvas.h); text is FreeType with DejaVu Sans (text.h).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/particles.h"
#include "render/field_values.h"
#include "render/gl_canvas.h"
#include "render/image.h"

namespace nigori::render {

enum class FrameStyle {
    Auto,         ///< Interpolated for concentration, Discs for every other field
    Discs,        ///< one disc of diameter d0 per fluid particle
    Interpolated  ///< Shepard-normalised kernel interpolation onto the pixels
};

/// Parses "auto", "discs", "interpolated"; throws std::invalid_argument otherwise.
FrameStyle ParseFrameStyle(const std::string& name);

/// A world rectangle (m).
struct ViewBox {
    double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
};

struct FrameOptions {
    int width = 1600;  ///< px
    int height = 600;  ///< px; 0: as tall as the view's aspect ratio needs at this width
    std::string field = "concentration";  ///< a registry field (DrawableFields())
    FrameStyle style = FrameStyle::Auto;
    std::string colormap = "viridis";
    std::optional<ViewBox> view;      ///< default: DefaultView of the first snapshot
    std::optional<ValueRange> range;  ///< colour-bar range; default: NiceRange of the data
    double spacing = 0;               ///< m, particle spacing d0; 0: EstimateSpacing
    double smoothingRatio = 1.2;      ///< h / d0 of the interpolation kernel
    double depositScale = 0;          ///< exaggeration of the deposit band; 0: automatic
    double porosity = 0.4;            ///< of the deposited layer (thickness from volume)
    int timeDecimals = 2;             ///< decimals of the time label
};

/// One time of a figure.
struct Snapshot {
    const ParticleArrays* particles = nullptr;
    double time = 0;  ///< s
};

/// A rectangle of a frame (px, top-left origin; x1 and y1 exclusive).
struct PixelBox {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool Empty() const { return x1 <= x0 || y1 <= y0; }
    /// Whether the two share a pixel.
    bool Overlaps(const PixelBox& o) const {
        return !Empty() && !o.Empty() && x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1;
    }
};

/// One decoration of a frame ("time label 0", "colour bar", "tick label 0.5",
/// "colour-bar label", "scale bar", "scale label", "deposit swatch", "deposit label") and the
/// box it was drawn in (text: its advance and the font's ascent to descent).
struct Decoration {
    std::string what;
    PixelBox box;
};

/// Where the last frame put its parts (px, top-left origin).
struct FrameGeometry {
    std::vector<PlotArea> plots;  ///< one per snapshot, top to bottom
    bool verticalBar = true;      ///< colour bar at the right (else under the plots)
    int barX = 0, barY = 0, barW = 0, barH = 0;
    ViewBox view;        ///< world rectangle of every plot
    ValueRange range;    ///< of the colour bar
    double spacing = 0;  ///< m, d0 used
    double depositScale = 1;
    std::vector<Decoration> decorations;  ///< in the order drawn
};

/// Seconds spent in each stage of the last frame.
struct FrameTimings {
    double prepare = 0;      ///< gathering positions and values (CPU)
    double render = 0;       ///< discs, walls and deposit (GL)
    double interpolate = 0;  ///< Shepard splat and resolve (GL)
    double readback = 0;     ///< copying the GL frame out
    double decorate = 0;     ///< colour bar, text, scale bar (CPU)
};

class FrameRenderer {
  public:
    /// Creates the OSMesa context and loads the font. Throws std::runtime_error if either
    /// fails.
    FrameRenderer();
    ~FrameRenderer();
    FrameRenderer(const FrameRenderer&) = delete;
    FrameRenderer& operator=(const FrameRenderer&) = delete;

    /// One frame of p at time t (s). Throws std::invalid_argument for a bad option (unknown
    /// field or colour map, empty view or range, size out of 16..16384 a side or over 2^27
    /// pixels in all, e.g. 16384x16384; 16384x8192 is the largest full-width frame).
    Image Render(const ParticleArrays& p, double time, const FrameOptions& opt);

    /// The snapshots stacked top to bottom, each labelled with its time, sharing view, range
    /// and one colour bar (like Fig. 2 of the paper).
    Image RenderPanels(const std::vector<Snapshot>& panels, const FrameOptions& opt);

    const FrameTimings& Timings() const { return timings; }
    const FrameGeometry& Geometry() const { return geometry; }

    /// The bounding box of the particles that are not retired, widened by one spacing.
    static ViewBox DefaultView(const ParticleArrays& p, double d0);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl;
    FrameTimings timings;
    FrameGeometry geometry;
};

/// Background, wall and deposit colours of every frame.
constexpr Rgba8 BackgroundColour{255, 255, 255, 255};
constexpr Rgba8 WallColour{150, 150, 150, 255};
constexpr Rgba8 DepositColour{196, 154, 98, 255};
/// Fluid particles when the frame shows a field that lives on the walls.
constexpr Rgba8 NeutralFluidColour{200, 214, 230, 255};

}  // namespace nigori::render

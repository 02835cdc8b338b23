#pragma once
/// The OpenGL part of a frame: an off-screen OSMesa context (llvmpipe, no X server, no
/// DISPLAY) and the few draws a frame needs, all in GLSL 3.30 core.
///
/// Particles are point sprites (the fastest primitive on llvmpipe, deps.md §3); a sprite wider
/// than the implementation's largest point becomes a quad in a geometry shader. The viewport
/// reaches past the plot area by a sprite radius and a scissor cuts it back, so particles just
/// outside the view still paint their visible part (GL drops a point whose centre is clipped).
///
/// Interpolated mode (Shepard): every fluid particle splats W(r) v and W(r) (Wendland C2, support
/// 2h) into a two-channel float framebuffer with additive blending; a resolve pass divides, so
/// the pixel value is sum W v / sum W. A pixel is fluid where sum d0^2 W >= 0.45 (a lattice's
/// sum is 1/2 at its nominal free surface, half a spacing beyond the last row; 0.45 puts the
/// edge just outside the last row's discs, so a flat surface stays flat). A particle whose own
/// pixel falls below that (a lone drop) is drawn as its disc of diameter d0.
#include <cstddef>
#include <memory>

#include "render/colormap.h"
#include "render/image.h"

namespace nigori::render {

/// A pixel rectangle of the frame (top-left origin) showing a world rectangle of the given
/// size; positions passed to the draws are relative to the world rectangle's lower-left corner.
struct PlotArea {
    int x = 0, y = 0, width = 1, height = 1;  ///< px
    double worldWidth = 1, worldHeight = 1;   ///< m
};

class GlCanvas {
  public:
    /// Creates the OSMesa context. Throws std::runtime_error if OSMesa cannot give a GL 3.3
    /// core context.
    GlCanvas();
    ~GlCanvas();
    GlCanvas(const GlCanvas&) = delete;
    GlCanvas& operator=(const GlCanvas&) = delete;

    /// Start a frame of width x height px cleared to background.
    void Begin(int width, int height, Rgba8 background);
    /// Where the next draws go.
    void SetArea(const PlotArea& area);
    /// Colour map of Discs() and Interpolated().
    void SetColormap(const Colormap& map);

    /// Discs of diameter (m) at xy (n pairs), coloured by (value - lo) / (hi - lo).
    void Discs(const float* xy, const float* value, std::size_t n, float diameter, float lo,
               float hi);
    /// Discs of one colour.
    void SolidDiscs(const float* xy, std::size_t n, float diameter, Rgba8 colour);
    /// Shepard-interpolated field of n particles with smoothing length h and spacing d0 (m).
    void Interpolated(const float* xy, const float* value, std::size_t n, float h, float d0,
                      float lo, float hi);
    /// Filled triangles of one colour, 3 vertices (xy pairs) each.
    void Triangles(const float* xy, std::size_t vertices, Rgba8 colour);

    /// Wait until the draws so far are done (for timing stages).
    void Wait();
    /// Wait for the draws and return the frame (rows top to bottom). Valid until Begin().
    const Image& Finish();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl;
};

}  // namespace nigori::render

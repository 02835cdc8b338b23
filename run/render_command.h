#pragma once
/// `nigori render SRC ...`: frames, movies and panel figures of a run's saved fields (SRC as
/// in render_source.h), and the parsers of its option values.
#include <string>
#include <vector>

#include "render/frame_renderer.h"

namespace nigori {

struct RenderCommandOptions {
    std::string source;          ///< SRC
    std::string out;             ///< -o DEST: a directory (frame_NNNNN.png) or one .png file
    render::FrameOptions frame;  ///< field, size, style, colour map, view, range, spacing, ...
    bool sizeGiven = false;      ///< --size given (else a panel figure's height follows its view)
    std::vector<double> times;   ///< s, --times: the snapshots nearest to these
    double every = 0;            ///< s, --every: the snapshots nearest to multiples of this
    std::vector<double> panels;  ///< s, --panels: one figure of these times stacked
    std::string movie;           ///< --movie FILE.mp4
    double fps = 25;             ///< frames per second of the movie
    bool quiet = false;          ///< no progress lines
};

/// Run the command; returns the exit status (0 done, 1 error; messages on stderr).
int RenderCommand(const RenderCommandOptions& o);

/// "a,b,c" as numbers; count > 0 requires exactly that many. Throws std::invalid_argument
/// naming the option and what it expects (expected, e.g. "X0,X1,Y0,Y1 in metres").
std::vector<double> ParseNumberList(const std::string& text, const std::string& option,
                                    std::size_t count = 0, const std::string& expected = "");
/// --view X0,X1,Y0,Y1 (m, X0 < X1, Y0 < Y1). Throws std::invalid_argument.
render::ViewBox ParseView(const std::string& text);
/// --range LO,HI (LO < HI). Throws std::invalid_argument.
render::ValueRange ParseRange(const std::string& text);
/// Decimals of the time labels of frames at these times (s): enough to tell them apart and to
/// write each as it is (0.25 beside 1.25 and 2.75), from 1 to 6; 2 for one time.
int TimeDecimals(const std::vector<double>& times);
/// --size WxH. Throws std::invalid_argument.
void ParseSize(const std::string& text, int& width, int& height);

}  // namespace nigori

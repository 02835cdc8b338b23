/// [output]: where and how often results are written, with the keys of the in-run PNG frames
/// (io/frame_writer.h).
#include <fmt/format.h>

#include <algorithm>

#include "case/keys/builders.h"
#include "case/keys/tables.h"
#include "core/particles.h"

namespace nigori::casekeys {

namespace {

/// An output interval (s): 0 where allowed (off), else at least time.min_dt. Outputs land on
/// steps, so a shorter interval asks for steps below the smallest one and never ends (issue 15
/// item 2: 1e-320 hung before the first step).
KeyDef OutputInterval(KeyDef d, bool zeroAllowed) {
    d.allowedText = zeroAllowed ? "0 or >= time.min_dt" : ">= time.min_dt";
    d.check = [zeroAllowed](const Case& c, std::size_t, const KeyValue& v) -> std::string {
        const Real t = std::get<Real>(v);
        if (zeroAllowed && t == 0) return "";
        if (t < c.sim.time.minDt) {
            return fmt::format(
                "{} s is shorter than time.min_dt = {} s; outputs land on steps, so such an "
                "interval never ends: give {}at least time.min_dt",
                t, c.sim.time.minDt, zeroAllowed ? "0 (off) or " : "");
        }
        return "";
    };
    return d;
}

/// dir, the field and diagnostics intervals and the checkpoints.
void AddFileKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Text("output.dir", "output directory; empty: the one given with -o",
                        NIGORI_FIELD(c.output.dir)));
    keys.push_back(
        OutputInterval(Number("output.field_every", "s", AtLeast(0),
                              "interval of particle field output; 0: first and last only",
                              NIGORI_FIELD(c.output.fieldEvery)),
                       true));
    keys.push_back(OutputInterval(
        Number("output.diagnostics_every", "s", GreaterThan(0), "interval of diagnostics.csv rows",
               NIGORI_FIELD(c.output.diagnosticsEvery)),
        false));
    keys.push_back(OutputInterval(
        Number("output.checkpoint_every", "s", AtLeast(0),
               "simulated time between checkpoints in OUT/checkpoints (taken after the first "
               "step that reaches it and leaves a restart point, at most pressure.amg_reuse - 1 "
               "steps later); 0: only at the end and on SIGINT/SIGTERM",
               NIGORI_FIELD(c.output.checkpointEvery)),
        true));
    keys.push_back(Number("output.checkpoint_wall_minutes", "min", AtLeast(0),
                          "wall time between checkpoints, besides checkpoint_every; 0: off",
                          NIGORI_FIELD(c.output.checkpointWallMinutes)));
    keys.push_back(Integer("output.checkpoint_keep", AtLeast(0),
                           "keep only the newest this many checkpoints of the run; 0: all",
                           NIGORI_FIELD(c.output.checkpointKeep)));
}

/// output.frame_field: a field of the particle registry but position.
KeyDef FrameField() {
    KeyDef field =
        Text("output.frame_field", "particle field the frames show (vectors by magnitude)",
             NIGORI_FIELD(c.output.frameField));
    std::vector<std::string> fields;
    for (const FieldInfo& f : ParticleArrays().Fields())
        if (f.name != "position") fields.push_back(f.name);
    field.allowedText = "a field of the registry but position (nigori run --help lists them)";
    field.check = [fields](const Case&, std::size_t, const KeyValue& v) -> std::string {
        const auto& name = std::get<std::string>(v);
        if (std::find(fields.begin(), fields.end(), name) != fields.end()) return "";
        return fmt::format("unknown field \"{}\"; fields that can be drawn: {}", name,
                           fmt::join(fields, ", "));
    };
    return field;
}

/// output.frame_size: "WxH", stored as frameWidth and frameHeight.
KeyDef FrameSize() {
    KeyDef size = Base("output.frame_size", KeyType::String, "px", "width x height of the frames");
    size.allowedText = fmt::format("\"WxH\", each {}..{}, W x H <= {}", MinFrameSize, MaxFrameSize,
                                   MaxFramePixels);
    size.check = [](const Case&, std::size_t, const KeyValue& v) -> std::string {
        int w = 0, h = 0;
        if (ParseFrameSize(std::get<std::string>(v), w, h)) return "";
        return fmt::format("expected \"WxH\" in pixels, {}, e.g. \"1600x600\"; got \"{}\"",
                           FrameSizeLimits(), std::get<std::string>(v));
    };
    size.set = [](Case& c, std::size_t, const KeyValue& v) {
        ParseFrameSize(std::get<std::string>(v), c.output.frameWidth, c.output.frameHeight);
    };
    size.get = [](const Case& c, std::size_t) -> std::optional<KeyValue> {
        return Some<std::string>(fmt::format("{}x{}", c.output.frameWidth, c.output.frameHeight));
    };
    return size;
}

/// output.frame_range: automatic unless given.
KeyDef FrameRange() {
    KeyDef range = Base("output.frame_range", KeyType::Vec2, "",
                        "colour-bar range [lo, hi] of the frames, in the field's unit");
    range.defaultText =
        "automatic: concentration [0, its largest value in the first frame], fixed for the run; "
        "any other field, each frame's own range";
    range.allowedText = "lo < hi";
    range.unsetNote = "not given, so the frames choose their colour range";
    range.check = [](const Case&, std::size_t, const KeyValue& v) -> std::string {
        const Vec2& r = std::get<Vec2>(v);
        return r.x() < r.y() ? "" : "needs lo < hi in [lo, hi]";
    };
    range.set = [](Case& c, std::size_t, const KeyValue& v) {
        c.output.frameRangeAutomatic = false;
        c.output.frameRange = std::get<Vec2>(v);
    };
    range.get = [](const Case& c, std::size_t) -> std::optional<KeyValue> {
        if (c.output.frameRangeAutomatic) return std::nullopt;
        return Some<Vec2>(c.output.frameRange);
    };
    return range;
}

}  // namespace

void AddOutputKeys(std::vector<KeyDef>& keys) {
    AddFileKeys(keys);
    keys.push_back(OutputInterval(Number("output.frame_every", "s", AtLeast(0),
                                         "interval of PNG frames OUT/frames/frame_NNNNN.png "
                                         "(NNNNN = t / frame_every); 0: no frames",
                                         NIGORI_FIELD(c.output.frameEvery)),
                                  true));
    keys.push_back(FrameField());
    keys.push_back(FrameSize());
    keys.push_back(FrameRange());
}

}  // namespace nigori::casekeys

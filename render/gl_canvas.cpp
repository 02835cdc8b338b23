#include "render/gl_canvas.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/osmesa.h>
// Must follow osmesa.h (which brings gl.h).
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/fp_guard.h"

namespace nigori::render {

namespace {

// Particles: world position (relative to the area's lower-left corner) to clip space; the
// centre in window pixels goes to the fragment shader, which measures its own distance.
constexpr const char* PointVertex = R"(
layout(location = 0) in vec2 position;
layout(location = 1) in float value;
uniform vec2 worldLo;
uniform vec2 worldSize;
uniform vec4 viewport;
uniform float sizePx;
#ifdef WITH_GS
out float gsValue;
flat out vec2 gsCentre;
#define OUT_VALUE gsValue
#define OUT_CENTRE gsCentre
#else
out float vValue;
flat out vec2 vCentre;
#define OUT_VALUE vValue
#define OUT_CENTRE vCentre
#endif
void main() {
    vec2 ndc = (position - worldLo) / worldSize * 2.0 - 1.0;
    gl_Position = vec4(ndc, 0.0, 1.0);
    gl_PointSize = sizePx;
    OUT_VALUE = value;
    OUT_CENTRE = viewport.xy + (ndc * 0.5 + 0.5) * viewport.zw;
}
)";

// Sprites wider than the largest point: one quad per particle.
constexpr const char* QuadGeometry = R"(
layout(points) in;
layout(triangle_strip, max_vertices = 4) out;
in float gsValue[];
flat in vec2 gsCentre[];
uniform vec4 viewport;
uniform float sizePx;
out float vValue;
flat out vec2 vCentre;
void main() {
    vec2 extent = vec2(sizePx) / viewport.zw;
    for (int k = 0; k < 4; ++k) {
        vec2 corner = vec2((k & 1) == 0 ? -1.0 : 1.0, k < 2 ? -1.0 : 1.0);
        gl_Position = gl_in[0].gl_Position + vec4(corner * extent, 0.0, 0.0);
        vValue = gsValue[0];
        vCentre = gsCentre[0];
        EmitVertex();
    }
    EndPrimitive();
}
)";

// A disc of radius radiusPx with a one-pixel anti-aliased rim, coloured by the map or solid.
constexpr const char* DiscFragment = R"(
in float vValue;
flat in vec2 vCentre;
uniform float radiusPx;
uniform bool useMap;
uniform vec4 solid;
uniform vec2 range;
uniform sampler1D cmap;
out vec4 colour;
void main() {
    float a = clamp(radiusPx + 0.5 - distance(gl_FragCoord.xy, vCentre), 0.0, 1.0);
    if (a <= 0.0) discard;
    float t = clamp((vValue - range.x) / (range.y - range.x), 0.0, 1.0);
    vec3 c = useMap ? texture(cmap, (t * 255.0 + 0.5) / 256.0).rgb : solid.rgb;
    colour = vec4(c, a);
}
)";

// Shepard splat: (W v, W) with W / alpha of Wendland C2 at q = r / h.
constexpr const char* SplatFragment = R"(
in float vValue;
flat in vec2 vCentre;
uniform float hPx;
out vec2 sums;
void main() {
    float q = distance(gl_FragCoord.xy, vCentre) / hPx;
    if (q >= 2.0) discard;
    float s = 1.0 - 0.5 * q;
    float w = s * s * s * s * (2.0 * q + 1.0);
    sums = vec2(w * vValue, w);
}
)";

constexpr const char* FullScreenVertex = R"(
void main() {
    vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    gl_Position = vec4(p, 0.0, 1.0);
}
)";

// Shepard resolve: value = sum W v / sum W where the pixel is fluid (see the header).
constexpr const char* ResolveFragment = R"(
uniform sampler2D sums;
uniform sampler1D cmap;
uniform vec2 range;
uniform float norm;
uniform float edge;
out vec4 colour;
void main() {
    vec2 a = texelFetch(sums, ivec2(gl_FragCoord.xy), 0).rg;
    if (a.g <= 0.0) discard;
    float cover = smoothstep(THRESHOLD - edge, THRESHOLD + edge, a.g * norm);
    if (cover <= 0.0) discard;
    float t = clamp((a.r / a.g - range.x) / (range.y - range.x), 0.0, 1.0);
    colour = vec4(texture(cmap, (t * 255.0 + 0.5) / 256.0).rgb, cover);
}
)";

// Lone drops: a disc of diameter d0 for each particle whose own pixel is not fluid in the
// resolved field (its Shepard sum there is below the threshold).
constexpr const char* DropFragment = R"(
in float vValue;
flat in vec2 vCentre;
uniform float radiusPx;
uniform vec2 range;
uniform sampler1D cmap;
uniform sampler2D sums;
uniform float norm;
out vec4 colour;
void main() {
    if (texelFetch(sums, ivec2(vCentre), 0).g * norm >= THRESHOLD) discard;
    float a = clamp(radiusPx + 0.5 - distance(gl_FragCoord.xy, vCentre), 0.0, 1.0);
    if (a <= 0.0) discard;
    float t = clamp((vValue - range.x) / (range.y - range.x), 0.0, 1.0);
    colour = vec4(texture(cmap, (t * 255.0 + 0.5) / 256.0).rgb, a);
}
)";

/// sum d0^2 W at which a pixel counts as fluid (see the header).
constexpr const char* ThresholdDefine = "#define THRESHOLD 0.45\n";

constexpr const char* TriangleVertex = R"(
layout(location = 0) in vec2 position;
uniform vec2 worldLo;
uniform vec2 worldSize;
void main() { gl_Position = vec4((position - worldLo) / worldSize * 2.0 - 1.0, 0.0, 1.0); }
)";

constexpr const char* SolidFragment = R"(
uniform vec4 solid;
out vec4 colour;
void main() { colour = solid; }
)";

GLuint Compile(GLenum kind, const std::string& body, const std::string& defines) {
    const std::string source = "#version 330 core\n" + defines + body;
    const GLuint s = glCreateShader(kind);
    const char* text = source.c_str();
    glShaderSource(s, 1, &text, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        throw std::runtime_error(std::string("OpenGL shader does not compile: ") + log);
    }
    return s;
}

GLuint Link(const char* vertex, const char* geometry, const char* fragment,
            const std::string& defines = "") {
    const GLuint p = glCreateProgram();
    std::vector<GLuint> shaders = {Compile(GL_VERTEX_SHADER, vertex, defines),
                                   Compile(GL_FRAGMENT_SHADER, fragment, defines)};
    if (geometry != nullptr) shaders.push_back(Compile(GL_GEOMETRY_SHADER, geometry, defines));
    for (const GLuint s : shaders) glAttachShader(p, s);
    glLinkProgram(p);
    for (const GLuint s : shaders) glDeleteShader(s);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetProgramInfoLog(p, sizeof log, nullptr, log);
        throw std::runtime_error(std::string("OpenGL program does not link: ") + log);
    }
    return p;
}

GLint Uniform(GLuint program, const char* name) { return glGetUniformLocation(program, name); }

/// A pair of programs for sprites: point sprites, and quads from a geometry shader.
struct SpriteProgram {
    GLuint points = 0, quads = 0;
};

}  // namespace

struct GlCanvas::Impl {
    OSMesaContext context = nullptr;
    Image frame;  ///< the OSMesa colour buffer
    GLuint vao = 0, positionBuffer = 0, valueBuffer = 0;
    SpriteProgram disc, splat, drop;
    GLuint resolve = 0, triangles = 0;
    GLuint colormap = 0;
    GLuint sumsTexture = 0, sumsFramebuffer = 0;
    int sumsWidth = 0, sumsHeight = 0;
    float maxPoint = 1;
    PlotArea area;

    /// Viewport (window pixels, bottom-up) of the area widened by margin px on each side, and
    /// the matching world rectangle; scissor to the area itself.
    void UseArea(GLuint program, int margin) {
        const int vx = area.x - margin;
        const int vy = frame.height - (area.y + area.height) - margin;
        const int vw = area.width + 2 * margin, vh = area.height + 2 * margin;
        glViewport(vx, vy, vw, vh);
        glEnable(GL_SCISSOR_TEST);
        glScissor(area.x, frame.height - (area.y + area.height), area.width, area.height);
        const double sx = area.width / area.worldWidth, sy = area.height / area.worldHeight;
        glUniform2f(Uniform(program, "worldLo"), static_cast<float>(-margin / sx),
                    static_cast<float>(-margin / sy));
        glUniform2f(Uniform(program, "worldSize"), static_cast<float>(vw / sx),
                    static_cast<float>(vh / sy));
        glUniform4f(Uniform(program, "viewport"), static_cast<float>(vx), static_cast<float>(vy),
                    static_cast<float>(vw), static_cast<float>(vh));
    }

    double PixelsPerMetre() const { return area.width / area.worldWidth; }

    void Upload(const float* xy, const float* value, std::size_t n) {
        glBindVertexArray(vao);
        glBindBuffer(GL_ARRAY_BUFFER, positionBuffer);
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(2 * n * sizeof(float)), xy,
                     GL_STREAM_DRAW);
        glEnableVertexAttribArray(0);
        glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
        if (value != nullptr) {
            glBindBuffer(GL_ARRAY_BUFFER, valueBuffer);
            glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(n * sizeof(float)), value,
                         GL_STREAM_DRAW);
            glEnableVertexAttribArray(1);
            glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, 0, nullptr);
        } else {
            glDisableVertexAttribArray(1);
            glVertexAttrib1f(1, 0.0f);
        }
    }

    /// Draw n sprites of diameter sizePx with the point or the quad program; returns it bound.
    GLuint Sprites(const SpriteProgram& prog, std::size_t n, float sizePx,
                   const std::function<void(GLuint)>& uniforms) {
        const GLuint p = sizePx <= maxPoint ? prog.points : prog.quads;
        glUseProgram(p);
        UseArea(p, static_cast<int>(std::ceil(0.5f * sizePx)) + 1);
        glUniform1f(Uniform(p, "sizePx"), sizePx);
        uniforms(p);
        glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(n));
        return p;
    }

    void EnsureSums(int width, int height) {
        if (sumsWidth == width && sumsHeight == height) return;
        glBindTexture(GL_TEXTURE_2D, sumsTexture);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RG32F, width, height, 0, GL_RG, GL_FLOAT, nullptr);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glBindFramebuffer(GL_FRAMEBUFFER, sumsFramebuffer);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, sumsTexture, 0);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            throw std::runtime_error(
                "OSMesa has no float (RG32F) framebuffer of " + std::to_string(width) + "x" +
                std::to_string(height) +
                " px for the interpolated style; draw a smaller frame (--size) or --style discs");
        }
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        sumsWidth = width;
        sumsHeight = height;
    }
};

GlCanvas::GlCanvas() : impl(std::make_unique<Impl>()) {
    FpTrapsOff fp;
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              3,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              3,
                              0};
    impl->context = OSMesaCreateContextAttribs(attributes, nullptr);
    if (impl->context == nullptr) {
        throw std::runtime_error(
            "OSMesa could not create an OpenGL 3.3 core context (Debian package libosmesa6)");
    }
    impl->frame = Image(16, 16);
    if (!OSMesaMakeCurrent(impl->context, impl->frame.rgba.data(), GL_UNSIGNED_BYTE, 16, 16)) {
        OSMesaDestroyContext(impl->context);
        throw std::runtime_error("OSMesa could not bind its framebuffer");
    }
    OSMesaPixelStore(OSMESA_Y_UP, 0);
    try {
        impl->disc = {Link(PointVertex, nullptr, DiscFragment),
                      Link(PointVertex, QuadGeometry, DiscFragment, "#define WITH_GS\n")};
        impl->splat = {Link(PointVertex, nullptr, SplatFragment),
                       Link(PointVertex, QuadGeometry, SplatFragment, "#define WITH_GS\n")};
        impl->drop = {Link(PointVertex, nullptr, DropFragment, ThresholdDefine),
                      Link(PointVertex, QuadGeometry, DropFragment,
                           std::string("#define WITH_GS\n") + ThresholdDefine)};
        impl->resolve = Link(FullScreenVertex, nullptr, ResolveFragment, ThresholdDefine);
        impl->triangles = Link(TriangleVertex, nullptr, SolidFragment);
    } catch (...) {
        OSMesaDestroyContext(impl->context);
        throw;
    }
    glGenVertexArrays(1, &impl->vao);
    glGenBuffers(1, &impl->positionBuffer);
    glGenBuffers(1, &impl->valueBuffer);
    glGenTextures(1, &impl->colormap);
    glGenTextures(1, &impl->sumsTexture);
    glGenFramebuffers(1, &impl->sumsFramebuffer);
    glEnable(GL_PROGRAM_POINT_SIZE);
    GLfloat range[2] = {1, 1};
    glGetFloatv(GL_POINT_SIZE_RANGE, range);
    impl->maxPoint = range[1];
    SetColormap(Colormap::Get("viridis"));
    // llvmpipe renders about twice as slowly until the first glReadPixels of a context
    // (deps.md §3); one pixel now settles that.
    std::uint8_t pixel[4];
    glReadPixels(0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, pixel);
}

GlCanvas::~GlCanvas() {
    FpTrapsOff fp;
    OSMesaMakeCurrent(impl->context, impl->frame.rgba.data(), GL_UNSIGNED_BYTE, impl->frame.width,
                      impl->frame.height);
    glDeleteFramebuffers(1, &impl->sumsFramebuffer);
    glDeleteTextures(1, &impl->sumsTexture);
    glDeleteTextures(1, &impl->colormap);
    glDeleteBuffers(1, &impl->valueBuffer);
    glDeleteBuffers(1, &impl->positionBuffer);
    glDeleteVertexArrays(1, &impl->vao);
    for (const GLuint p :
         {impl->disc.points, impl->disc.quads, impl->splat.points, impl->splat.quads,
          impl->drop.points, impl->drop.quads, impl->resolve, impl->triangles})
        glDeleteProgram(p);
    OSMesaDestroyContext(impl->context);
}

void GlCanvas::Begin(int width, int height, Rgba8 background) {
    FpTrapsOff fp;
    if (width != impl->frame.width || height != impl->frame.height)
        impl->frame = Image(width, height);
    // Every frame: another canvas may have made its own context current meanwhile.
    if (!OSMesaMakeCurrent(impl->context, impl->frame.rgba.data(), GL_UNSIGNED_BYTE, width,
                           height)) {
        throw std::runtime_error("OSMesa could not bind a framebuffer of " + std::to_string(width) +
                                 "x" + std::to_string(height));
    }
    OSMesaPixelStore(OSMESA_Y_UP, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDisable(GL_SCISSOR_TEST);
    glViewport(0, 0, width, height);
    glClearColor(background.r / 255.0f, background.g / 255.0f, background.b / 255.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_BLEND);
    // Colour blends over; the frame stays opaque.
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
}

void GlCanvas::SetArea(const PlotArea& area) { impl->area = area; }

void GlCanvas::SetColormap(const Colormap& map) {
    FpTrapsOff fp;
    glBindTexture(GL_TEXTURE_1D, impl->colormap);
    glTexImage1D(GL_TEXTURE_1D, 0, GL_RGB32F, Colormap::Size, 0, GL_RGB, GL_FLOAT,
                 map.Entries().data());
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
}

void GlCanvas::Discs(const float* xy, const float* value, std::size_t n, float diameter, float lo,
                     float hi) {
    if (n == 0) return;
    FpTrapsOff fp;
    impl->Upload(xy, value, n);
    const float sizePx = static_cast<float>(diameter * impl->PixelsPerMetre());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_1D, impl->colormap);
    impl->Sprites(impl->disc, n, sizePx + 1, [&](GLuint p) {
        glUniform1f(Uniform(p, "radiusPx"), 0.5f * sizePx);
        glUniform1i(Uniform(p, "useMap"), 1);
        glUniform2f(Uniform(p, "range"), lo, hi > lo ? hi : lo + 1);
        glUniform1i(Uniform(p, "cmap"), 0);
    });
}

void GlCanvas::SolidDiscs(const float* xy, std::size_t n, float diameter, Rgba8 colour) {
    if (n == 0) return;
    FpTrapsOff fp;
    impl->Upload(xy, nullptr, n);
    const float sizePx = static_cast<float>(diameter * impl->PixelsPerMetre());
    impl->Sprites(impl->disc, n, sizePx + 1, [&](GLuint p) {
        glUniform1f(Uniform(p, "radiusPx"), 0.5f * sizePx);
        glUniform1i(Uniform(p, "useMap"), 0);
        glUniform4f(Uniform(p, "solid"), colour.r / 255.0f, colour.g / 255.0f, colour.b / 255.0f,
                    1.0f);
        glUniform2f(Uniform(p, "range"), 0, 1);
    });
}

void GlCanvas::Interpolated(const float* xy, const float* value, std::size_t n, float h, float d0,
                            float lo, float hi) {
    if (n == 0) return;
    FpTrapsOff fp;
    Impl& m = *impl;
    m.EnsureSums(m.frame.width, m.frame.height);
    m.Upload(xy, value, n);
    const auto pxPerM = static_cast<float>(m.PixelsPerMetre());
    const float hPx = h * pxPerM;

    // Sums of this area only.
    glBindFramebuffer(GL_FRAMEBUFFER, m.sumsFramebuffer);
    glEnable(GL_SCISSOR_TEST);
    glScissor(m.area.x, m.frame.height - (m.area.y + m.area.height), m.area.width, m.area.height);
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    glBlendFunc(GL_ONE, GL_ONE);
    // A sprite of side 4h holds every pixel centre within the support 2h.
    m.Sprites(m.splat, n, 4 * hPx + 1, [&](GLuint p) { glUniform1f(Uniform(p, "hPx"), hPx); });

    // Resolve into the frame.
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
    glUseProgram(m.resolve);
    glViewport(m.area.x, m.frame.height - (m.area.y + m.area.height), m.area.width, m.area.height);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, m.sumsTexture);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_1D, m.colormap);
    const float range[2] = {lo, hi > lo ? hi : lo + 1};
    // sum d0^2 W = norm * sum (W / alpha), alpha = 7 / (4 pi h^2).
    const float norm = 7 * d0 * d0 / (4 * 3.14159265f * h * h);
    glUniform1i(Uniform(m.resolve, "sums"), 0);
    glUniform1i(Uniform(m.resolve, "cmap"), 1);
    glUniform2f(Uniform(m.resolve, "range"), range[0], range[1]);
    glUniform1f(Uniform(m.resolve, "norm"), norm);
    // The Shepard sum falls by ~2/3 per spacing at a free surface: a rim about a pixel wide.
    const float pxPerD0 = d0 * pxPerM;
    glUniform1f(Uniform(m.resolve, "edge"),
                std::clamp(0.33f / std::max(pxPerD0, 1e-3f), 0.02f, 0.2f));
    glDrawArrays(GL_TRIANGLES, 0, 3);

    // Drops too small for the field's threshold: their own discs.
    m.Sprites(m.drop, n, pxPerD0 + 1, [&](GLuint p) {
        glUniform1f(Uniform(p, "radiusPx"), 0.5f * pxPerD0);
        glUniform2f(Uniform(p, "range"), range[0], range[1]);
        glUniform1f(Uniform(p, "norm"), norm);
        glUniform1i(Uniform(p, "sums"), 0);
        glUniform1i(Uniform(p, "cmap"), 1);
    });
    glActiveTexture(GL_TEXTURE0);
}

void GlCanvas::Triangles(const float* xy, std::size_t vertices, Rgba8 colour) {
    if (vertices < 3) return;
    FpTrapsOff fp;
    Impl& m = *impl;
    m.Upload(xy, nullptr, vertices);
    glUseProgram(m.triangles);
    m.UseArea(m.triangles, 0);
    glUniform4f(Uniform(m.triangles, "solid"), colour.r / 255.0f, colour.g / 255.0f,
                colour.b / 255.0f, 1.0f);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices - vertices % 3));
}

void GlCanvas::Wait() {
    FpTrapsOff fp;
    // A fence, not glFinish: on OSMesa glFinish also copies the whole frame out.
    GLsync fence = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
    glClientWaitSync(fence, GL_SYNC_FLUSH_COMMANDS_BIT, 60'000'000'000);
    glDeleteSync(fence);
}

const Image& GlCanvas::Finish() {
    FpTrapsOff fp;
    glFinish();
    return impl->frame;
}

}  // namespace nigori::render

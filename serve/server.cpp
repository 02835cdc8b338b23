#include "serve/server.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "io/deposit_writer.h"
#include "render/frame_renderer.h"
#include "serve_assets.h"

namespace nigori::serve {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

bool IsLoopback(const std::string& a) {
    if (a == "localhost" || a == "::1") return true;
    in_addr v4{};
    return inet_pton(AF_INET, a.c_str(), &v4) == 1 && (ntohl(v4.s_addr) >> 24) == 127;
}

bool LoopbackHost(const std::string& host) {
    if (host.empty()) return true;  // HTTP/1.0 clients send none
    std::string name = host;
    if (name.front() == '[') {  // [::1]:8765
        const std::size_t close = name.find(']');
        name = close == std::string::npos ? name : name.substr(1, close - 1);
    } else if (const std::size_t colon = name.rfind(':'); colon != std::string::npos) {
        name = name.substr(0, colon);
    }
    return IsLoopback(name);
}

std::string NewToken() {
    std::random_device rd;
    std::string t;
    for (int k = 0; k < 4; ++k) t += fmt::format("{:08x}", rd());
    return t;
}

std::string ResolveServedFile(const std::string& root, const std::string& relative,
                              const std::string& rawTarget) {
    std::string lower = rawTarget;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    for (const char* bad : {"%2f", "%5c", "%2e", "%00", "%25"})
        if (lower.find(bad) != std::string::npos) return "";
    if (relative.empty() || relative.find('\\') != std::string::npos ||
        relative.find('\0') != std::string::npos || relative.front() == '/')
        return "";
    fs::path path = fs::path(root);
    std::error_code ec;
    if (!fs::is_directory(path, ec) || fs::is_symlink(path, ec)) return "";
    std::size_t start = 0;
    while (start <= relative.size()) {
        const std::size_t end = std::min(relative.find('/', start), relative.size());
        const std::string part = relative.substr(start, end - start);
        // Every component is a plain name: no "", ".", ".." or hidden file.
        if (part.empty() || part.front() == '.') return "";
        path /= part;
        if (fs::is_symlink(path, ec)) return "";
        start = end + 1;
    }
    if (!fs::is_regular_file(path, ec)) return "";
    return path.string();
}

/// A token bucket per client address.
struct Server::RateLimiter {
    std::mutex m;
    struct Bucket {
        double tokens = 0;
        Clock::time_point last{};
    };
    std::map<std::string, Bucket> buckets;
    double rate, burst;
    RateLimiter(double r, double b) : rate(r), burst(b) {}
    bool Allow(const std::string& who) {
        std::lock_guard lock(m);
        const auto now = Clock::now();
        if (buckets.size() >= 4096 && buckets.count(who) == 0) {
            // Bounded memory: forget the buckets that have filled up again (idle clients).
            for (auto it = buckets.begin(); it != buckets.end();) {
                const double t =
                    it->second.tokens +
                    rate * std::chrono::duration<double>(now - it->second.last).count();
                it = t >= burst ? buckets.erase(it) : std::next(it);
            }
            if (buckets.size() >= 4096) return false;  // that many busy clients: refuse more
        }
        auto [it, fresh] = buckets.try_emplace(who);
        Bucket& b = it->second;
        if (fresh) {
            b.tokens = burst;
        } else {
            b.tokens = std::min(
                burst, b.tokens + rate * std::chrono::duration<double>(now - b.last).count());
        }
        b.last = now;
        if (b.tokens < 1) return false;
        b.tokens -= 1;
        return true;
    }
};

namespace {

void Error(httplib::Response& res, int status, const std::string& message) {
    res.status = status;
    res.set_content(Dump(json({{"error", message}})), "application/json");
}

double Param(const httplib::Request& req, const char* name, double fallback) {
    if (!req.has_param(name)) return fallback;
    const std::string text = req.get_param_value(name);
    try {
        std::size_t used = 0;
        const double v = std::stod(text, &used);
        if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
        return v;
    } catch (const std::exception&) {
        throw std::invalid_argument(fmt::format("{}: expected a number, got '{}'", name, text));
    }
}

/// "a,b,c,d" as numbers (count of them).
std::vector<double> List(const std::string& text, std::size_t count, const char* name) {
    std::vector<double> v;
    std::stringstream in(text);
    std::string part;
    while (std::getline(in, part, ',')) {
        try {
            std::size_t used = 0;
            v.push_back(std::stod(part, &used));
            if (used != part.size() || !std::isfinite(v.back())) throw std::invalid_argument(part);
        } catch (const std::exception&) {
            throw std::invalid_argument(fmt::format("{}: '{}' is not a number", name, part));
        }
    }
    if (v.size() != count)
        throw std::invalid_argument(
            fmt::format("{}: expected {} numbers, got '{}'", name, count, text));
    return v;
}

/// The deposit along the bed of a moment: `x,y,mass_per_area` (kg/m^2), as deposit.csv.
std::string DepositCsv(const Moment& mo) {
    const ParticleArrays& p = mo.particles;
    const std::vector<std::size_t> bed = BedParticles(p, mo.gravity);
    std::string text = "x,y,mass_per_area\n";
    const double perArea = mo.rhoS / mo.spacing;
    const bool any = !p.deposit.empty();
    for (const std::size_t i : bed)
        text += fmt::format("{},{},{}\n", p.x[i].x(), p.x[i].y(),
                            any ? perArea * static_cast<double>(p.deposit[i]) : 0.0);
    return text;
}

}  // namespace

Server::Server(Source& s, ServerOptions o)
    : source(s),
      opt(std::move(o)),
      http(std::make_unique<httplib::Server>()),
      limiter(std::make_unique<RateLimiter>(opt.requestsPerSecond, opt.burst)) {
    {
        std::ifstream in(opt.chartJs, std::ios::binary);
        if (!in) {
            throw std::runtime_error(fmt::format(
                "cannot read {} (the Chart.js library of the page): install the Debian package "
                "libjs-chart.js (tools/install-deps)",
                opt.chartJs));
        }
        chartJs.assign(std::istreambuf_iterator<char>(in), {});
    }
    const std::size_t threads = opt.threads;
    http->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
    http->set_payload_max_length(opt.maxBody);
    http->set_read_timeout(10, 0);
    http->set_write_timeout(5, 0);  // a stalled client lets go of its thread
    http->set_keep_alive_max_count(1000);
    // SO_REUSEADDR only: httplib's default, SO_REUSEPORT, let a second server bind a port in
    // use and share its requests with the first.
    http->set_socket_options([](socket_t sock) {
        int yes = 1;
        setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<void*>(&yes), sizeof(yes));
    });
    Routes();
    if (opt.port == 0) {
        port = http->bind_to_any_port(opt.bind);
        if (port <= 0)
            throw std::runtime_error(fmt::format("cannot bind {} to any port", opt.bind));
    } else {
        if (!http->bind_to_port(opt.bind, opt.port)) {
            throw std::runtime_error(fmt::format(
                "cannot bind {}:{} (in use, or not an address of this machine); give another "
                "--port, or --port 0 for any free one",
                opt.bind, opt.port));
        }
        port = opt.port;
    }
}

Server::~Server() { Stop(); }

void Server::Serve() { http->listen_after_bind(); }

void Server::Stop() {
    stopping = true;
    source.Shutdown();  // a request waiting on the session lets go
    if (http) http->stop();
}

void Server::Routes() {
    httplib::Server& h = *http;
    h.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        if (!limiter->Allow(req.remote_addr)) {
            Error(res, 429, "too many requests; slow down");
            return httplib::Server::HandlerResponse::Handled;
        }
        // Another site's page in the user's browser must not drive the server: a POST needs
        // the page's header (a cross-site request cannot send it without a preflight, which is
        // never answered), and the Host must be the server's own name (DNS rebinding).
        if (req.method == "POST" && req.get_header_value("X-Nigori-Request") != "1") {
            Error(res, 403, "a cross-site request is refused: send the header X-Nigori-Request: 1");
            return httplib::Server::HandlerResponse::Handled;
        }
        if (opt.token.empty() && !LoopbackHost(req.get_header_value("Host"))) {
            Error(res, 403,
                  "the Host header names no loopback address: open http://127.0.0.1:PORT/");
            return httplib::Server::HandlerResponse::Handled;
        }
        if (!opt.token.empty()) {
            std::string given = req.get_param_value("token");
            const std::string auth = req.get_header_value("Authorization");
            if (auth.rfind("Bearer ", 0) == 0) given = auth.substr(7);
            // Or the cookie the page got with the printed address, so that its own scripts and
            // styles (relative URLs without the query) load too.
            if (given.empty()) {
                const std::string cookies = req.get_header_value("Cookie");
                const std::size_t at = cookies.find("nigori_token=");
                if (at != std::string::npos) {
                    const std::size_t start = at + 13;
                    given = cookies.substr(start, cookies.find(';', start) - start);
                }
            }
            // Compared in time independent of where they differ.
            unsigned diff = given.size() == opt.token.size() ? 0 : 1;
            for (std::size_t k = 0; k < given.size() && k < opt.token.size(); ++k)
                diff |= static_cast<unsigned>(given[k] ^ opt.token[k]);
            if (diff != 0) {
                Error(res, 401,
                      "a token is needed: open the address nigori serve printed (?token=...)");
                return httplib::Server::HandlerResponse::Handled;
            }
            if (req.has_param("token"))
                res.set_header("Set-Cookie",
                               "nigori_token=" + opt.token + "; Path=/; HttpOnly; SameSite=Strict");
        }
        return httplib::Server::HandlerResponse::Unhandled;
    });
    h.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
            try {
                try {
                    std::rethrow_exception(ep);
                } catch (const Refused& e) {
                    Error(res, e.status, e.what());
                } catch (const std::invalid_argument& e) {
                    Error(res, 400, e.what());
                } catch (const std::exception& e) {
                    Error(res, 500, e.what());
                }
            } catch (...) {  // nothing may leave: httplib's thread would end the process
                res.status = 500;
                res.set_content("{\"error\": \"internal error\"}", "application/json");
            }
        });

    const auto asset = [&h](const char* path, const char* text, const char* type) {
        h.Get(path, [text, type](const httplib::Request&, httplib::Response& res) {
            res.set_header("Cache-Control", "no-cache");
            res.set_content(text, type);
        });
    };
    asset("/", assets::IndexHtml, "text/html; charset=utf-8");
    asset("/assets/app.js", assets::AppJs, "text/javascript; charset=utf-8");
    asset("/assets/style.css", assets::StyleCss, "text/css; charset=utf-8");
    h.Get("/assets/chart.js", [this](const httplib::Request&, httplib::Response& res) {
        res.set_header("Cache-Control", "max-age=3600");
        res.set_content(chartJs, "text/javascript; charset=utf-8");
    });

    h.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
        std::uint64_t v = 0;
        res.set_header("Cache-Control", "no-store");
        res.set_content(source.State(v), "application/json");
    });
    h.Get("/api/keys", [this](const httplib::Request&, httplib::Response& res) {
        res.set_content(source.Keys(), "application/json");
    });
    h.Get("/api/rows", [this](const httplib::Request& req, httplib::Response& res) {
        const double from = Param(req, "from", 0);
        if (!(from >= 0 && from <= 1e12) || from != std::floor(from))
            throw std::invalid_argument("from: a row number >= 0");
        res.set_header("Cache-Control", "no-store");
        res.set_content(source.Rows(req.get_param_value("branch"), static_cast<std::size_t>(from)),
                        "text/csv");
    });
    h.Get("/api/deposit", [this](const httplib::Request&, httplib::Response& res) {
        const auto mo = source.Latest(std::chrono::milliseconds(200));
        if (!mo) throw Refused(503, "no state yet");
        res.set_content(DepositCsv(*mo), "text/csv");
    });
    h.Get("/api/frame.png", [this](const httplib::Request& req, httplib::Response& res) {
        render::FrameOptions f;
        const double w = Param(req, "w", 960), hh = Param(req, "h", 0);
        if (!(w >= 16 && w <= 4096 && (hh == 0 || (hh >= 16 && hh <= 4096))))
            throw std::invalid_argument("w and h: 16 to 4096 pixels (h 0: the view's aspect)");
        f.width = static_cast<int>(w);
        f.height = static_cast<int>(hh);
        if (req.has_param("field")) f.field = req.get_param_value("field");
        if (req.has_param("colormap")) f.colormap = req.get_param_value("colormap");
        if (req.has_param("style")) f.style = render::ParseFrameStyle(req.get_param_value("style"));
        if (req.has_param("view")) {
            const auto v = List(req.get_param_value("view"), 4, "view");
            if (!(v[1] > v[0]) || !(v[3] > v[2]))
                throw std::invalid_argument("view: x0 < x1 and y0 < y1");
            for (const double x : v)
                if (!(std::abs(x) <= 1e6)) throw std::invalid_argument("view: |x|, |y| <= 1e6 m");
            if (!(v[1] - v[0] >= 1e-9 && v[3] - v[2] >= 1e-9))
                throw std::invalid_argument("view: at least 1 nm wide and high");
            f.view = render::ViewBox{v[0], v[1], v[2], v[3]};
        }
        if (req.has_param("range")) {
            const auto r = List(req.get_param_value("range"), 2, "range");
            if (!(r[1] > r[0])) throw std::invalid_argument("range: lo < hi");
            f.range = render::ValueRange{r[0], r[1]};
        }
        f.timeDecimals = 3;
        render::CheckDrawableField(f.field);
        const auto mo = source.Latest(std::chrono::milliseconds(150));
        if (!mo) throw Refused(503, "no state yet");
        const RenderedFrame fr = frames.Render(mo, f);
        const render::FrameGeometry& g = fr.geometry;
        if (!g.plots.empty()) {
            const render::PlotArea& a = g.plots.front();
            res.set_header("X-Nigori-Plot",
                           fmt::format("{},{},{},{}", a.x, a.y, a.width, a.height));
        }
        res.set_header("X-Nigori-View",
                       fmt::format("{},{},{},{}", g.view.x0, g.view.x1, g.view.y0, g.view.y1));
        res.set_header("X-Nigori-Range", fmt::format("{},{}", g.range.lo, g.range.hi));
        res.set_header("X-Nigori-Time", fmt::format("{}", mo->time));
        res.set_header("X-Nigori-Step", fmt::format("{}", mo->step));
        res.set_header("X-Nigori-Branch", mo->branch);
        res.set_header("X-Nigori-Seconds", fmt::format("{:.4f}", fr.drawSeconds + fr.pngSeconds));
        res.set_header("X-Nigori-Draw-Seconds", fmt::format("{:.4f}", fr.drawSeconds));
        res.set_header("X-Nigori-Png-Seconds", fmt::format("{:.4f}", fr.pngSeconds));
        res.set_header("X-Nigori-Cached", fr.cached ? "1" : "0");
        res.set_header("Cache-Control", "no-store");
        if (req.has_param("download")) {
            res.set_header("Content-Disposition",
                           fmt::format("attachment; filename=\"{}_{}_{}.png\"", mo->branch, f.field,
                                       mo->step));
        }
        res.set_content(fr.png, "image/png");
    });

    h.Get("/api/movie.mp4", [this](const httplib::Request& req, httplib::Response& res) {
        const double fps = Param(req, "fps", 10);
        if (!(fps >= 1 && fps <= 120)) throw std::invalid_argument("fps: 1 to 120");
        const std::string branch = req.get_param_value("branch");
        const std::string bytes = source.Movie(branch, fps);
        res.set_header("Content-Disposition", fmt::format("attachment; filename=\"{}.mp4\"",
                                                          branch.empty() ? "movie" : branch));
        res.set_content(bytes, "video/mp4");
    });

    h.Post("/api/command", [this](const httplib::Request& req, httplib::Response& res) {
        if (req.body.size() > 4096) throw Refused(413, "a command line has at most 4096 bytes");
        if (req.body.find('\n') != std::string::npos && req.body.find('\n') + 1 != req.body.size())
            throw std::invalid_argument("one command line per request");
        const double wait = Param(req, "wait", 0);
        const std::uint64_t id = source.Submit(req.body);
        json out = {{"id", id}};
        if (wait > 0) {
            const CommandOutcome c = source.Wait(
                id, std::chrono::milliseconds(static_cast<long>(1000 * std::min(wait, 600.0))));
            out["state"] = StateName(c.state);
            out["output"] = c.output;
        }
        res.set_content(Dump(out), "application/json");
    });
    h.Post("/api/pause", [this](const httplib::Request&, httplib::Response& res) {
        source.Pause();
        res.set_content("{}", "application/json");
    });

    h.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
        if (streams.fetch_add(1) >= opt.maxStreams) {
            streams.fetch_sub(1);
            throw Refused(503, "too many event streams are open");
        }
        res.set_header("Cache-Control", "no-store");
        auto seen = std::make_shared<std::uint64_t>(0);
        res.set_chunked_content_provider(
            "text/event-stream",
            [this, seen](std::size_t, httplib::DataSink& sink) {
                if (stopping) return false;
                std::uint64_t v = source.WaitForChange(*seen, std::chrono::milliseconds(1000));
                if (!sink.is_writable()) return false;
                std::string msg;
                if (v > *seen) {
                    const std::string state = source.State(v);
                    *seen = v;
                    msg = "event: state\ndata: " + state + "\n\n";
                } else {
                    msg = ": keep-alive\n\n";
                }
                return sink.write(msg.data(), msg.size());
            },
            [this](bool) { streams.fetch_sub(1); });
    });

    h.Get(R"(/files/(.+))", [this](const httplib::Request& req, httplib::Response& res) {
        const std::string rel = req.matches[1];
        for (const std::string& root : opt.roots) {
            const std::string file = ResolveServedFile(root, rel, req.target);
            if (file.empty()) continue;
            std::ifstream in(file, std::ios::binary);
            std::string bytes((std::istreambuf_iterator<char>(in)), {});
            const std::string ext = fs::path(file).extension().string();
            const std::map<std::string, std::string> types = {
                {".png", "image/png"},   {".mp4", "video/mp4"},  {".csv", "text/csv"},
                {".toml", "text/plain"}, {".log", "text/plain"}, {".xmf", "text/xml"}};
            const auto t = types.find(ext);
            res.set_content(bytes, t != types.end() ? t->second : "application/octet-stream");
            return;
        }
        Error(res, 404, "not a file of this session's run directories");
    });
}

}  // namespace nigori::serve

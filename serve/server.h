#pragma once
/// The HTTP face of `nigori serve` (cpp-httplib): one page and its assets, a JSON and CSV API
/// over a Source, frames as PNG, and server-sent events that tell the page when the state
/// changed. The routes and their answers are listed in docs/serve.md.
///
/// Security: a POST must carry `X-Nigori-Request: 1` (so another site's page in the user's
/// browser cannot send commands), and without a token the Host header must name a loopback
/// address (DNS rebinding). It binds 127.0.0.1 unless told otherwise; on any other address every
/// request must carry the token (header `Authorization: Bearer TOKEN` or `?token=TOKEN`), else 401.
/// It serves only its own assets and files below the source's run directories (no `..`, no encoded
/// separators, no symbolic links). Request bodies are bounded (413), each client address is
/// rate-limited (429), and at most a bounded number of event streams are open.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "serve/frame_service.h"
#include "serve/source.h"

namespace httplib {
class Server;
}

namespace nigori::serve {

struct ServerOptions {
    std::string bind = "127.0.0.1";
    int port = 8765;                  ///< 0: any free port (Port() says which)
    std::string token;                ///< required on every request when not empty
    std::vector<std::string> roots;   ///< run directories whose files /files/ serves
    std::size_t maxBody = 64 * 1024;  ///< bytes of a request body
    double requestsPerSecond = 60;    ///< per client address, sustained
    double burst = 240;               ///< requests a client may make at once
    int maxStreams = 24;              ///< event streams open at once
    std::size_t threads = 48;         ///< request threads (each open stream holds one)
    std::string chartJs = "/usr/share/javascript/chart.js/chart.min.js";  ///< libjs-chart.js
};

/// Whether an address is a loopback one (127.0.0.0/8, ::1, localhost): no token needed.
bool IsLoopback(const std::string& address);

/// Whether a Host header ("127.0.0.1:8765", "localhost", "[::1]:80") names a loopback address;
/// an empty one does too.
bool LoopbackHost(const std::string& host);

/// A random token of 32 hex digits (std::random_device).
std::string NewToken();

/// Whether a request path below /files/ may be served from root, and the file it names; ""
/// when it may not (a `..`, an empty, absolute or dotted component, a backslash, a NUL, an
/// encoded separator or dot in rawTarget, a symbolic link on the way, or not a regular file).
std::string ResolveServedFile(const std::string& root, const std::string& relative,
                              const std::string& rawTarget);

class Server {
  public:
    /// Binds the address (throws std::runtime_error naming it if it cannot); does not serve yet.
    Server(Source& source, ServerOptions options);
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    /// The port bound.
    int Port() const { return port; }
    /// Serves until Stop() (from another thread or a signal handler's thread).
    void Serve();
    void Stop();

  private:
    void Routes();

    Source& source;
    ServerOptions opt;
    std::unique_ptr<httplib::Server> http;
    FrameService frames;
    int port = 0;
    std::atomic<int> streams{0};
    std::atomic<bool> stopping{false};
    std::string chartJs;
    struct RateLimiter;
    std::unique_ptr<RateLimiter> limiter;
};

}  // namespace nigori::serve

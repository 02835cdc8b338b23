#include "serve/live_session.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>

#include "case/case_loader.h"
#include "io/diagnostics_writer.h"
#include "render/colormap.h"
#include "render/field_values.h"
#include "replay/checkpoint.h"
#include "serve/recorder.h"
#include "shell/session.h"

namespace nigori::serve {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

/// The commands kept with their output for the page's console.
constexpr std::size_t HistoryLength = 60;
/// Output kept of one command (its end: a long run's last lines matter).
constexpr std::size_t OutputLimit = 16 * 1024;
/// Wall time between two publications during a run.
constexpr auto PublishPeriod = std::chrono::milliseconds(100);

/// One word of a command line, quoted for SplitWords where it needs it.
std::string Quoted(const std::string& word) {
    if (!word.empty() && word.find_first_of(" \t'\"#") == std::string::npos) return word;
    if (word.find('\'') == std::string::npos) return "'" + word + "'";
    return "\"" + word + "\"";
}

/// A number for JSON: null where it is not finite (JSON has no NaN).
json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string HeaderOf(const RecordedRow& r) { return DiagnosticsWriter::Header(r.d) + ",t_f"; }

std::string LineOf(const RecordedRow& r) {
    const double tf =
        r.frontPassTime >= 0 ? static_cast<double>(r.d.time - r.frontPassTime) : std::nan("");
    return DiagnosticsWriter::Row(r.d) + "," + (std::isfinite(tf) ? fmt::format("{}", tf) : "nan");
}

/// The rows of one branch as CSV lines; rows whose columns differ from the last row's (a
/// probe changed by set) are left out.
void Lines(const std::vector<RecordedRow>& in, std::string& header,
           std::vector<std::string>& lines) {
    lines.clear();
    header = in.empty() ? "" : HeaderOf(in.back());
    for (const RecordedRow& r : in)
        if (HeaderOf(r) == header) lines.push_back(LineOf(r));
}

}  // namespace

LiveSession::LiveSession(LiveOptions options) : opt(std::move(options)) {
    cookie_io_functions_t io{};
    io.write = &LiveSession::CookieWrite;
    out = fopencookie(this, "w", io);
    if (out == nullptr) throw std::runtime_error("cannot open the session's output stream");
    std::setvbuf(out, nullptr, _IOLBF, 4096);
    worker = std::thread([this] { Work(); });
    // The first command loads the source; it runs even when the page may not change anything.
    std::string line = "load " + Quoted(opt.source);
    for (const std::string& o : opt.overrides) {
        line += ' ';
        line += Quoted(o);
    }
    std::uint64_t id = 0;
    {
        std::lock_guard lock(m);
        auto c = std::make_shared<CommandOutcome>();
        c->id = id = nextId++;
        c->line = line;
        queue.push_back(c);
        history.push_back(c);
    }
    wake.notify_all();
    const CommandOutcome loaded = Wait(id, std::chrono::hours(24));
    if (loaded.state != CommandOutcome::State::Done) {
        std::string why = loaded.output;
        while (!why.empty() && why.back() == '\n') why.pop_back();
        // The command's output reads "error: ..."; the caller prints its own "error: ".
        if (why.rfind("error: ", 0) == 0) why.erase(0, 7);
        {
            std::lock_guard lock(m);
            stop = true;
        }
        wake.notify_all();
        worker.join();
        std::fclose(out);
        throw std::runtime_error(why.empty() ? "the source did not load" : why);
    }
}

LiveSession::~LiveSession() {
    {
        std::lock_guard lock(m);
        stop = true;
        pause = true;
    }
    wake.notify_all();
    if (worker.joinable()) worker.join();
    if (out != nullptr) std::fclose(out);
}

ssize_t LiveSession::CookieWrite(void* self, const char* buf, std::size_t n) {
    static_cast<LiveSession*>(self)->Append(buf, n);
    return static_cast<ssize_t>(n);
}

void LiveSession::Append(const char* text, std::size_t n) {
    std::lock_guard lock(m);
    if (!running) return;
    std::string& o = running->output;
    o.append(text, n);
    if (o.size() > OutputLimit) {
        o.erase(0, o.size() - OutputLimit);
        o.replace(0, 4, "...\n");
    }
}

void LiveSession::Work() {
    shell::SessionOptions so;
    so.out = out;
    so.threads = opt.threads;
    so.interrupted = [this] {
        std::lock_guard lock(m);
        return pause;
    };
    so.stepped = [this](const shell::Session&) { Stepped(); };
    session = std::make_unique<shell::Session>(so);  // here: omp_set_num_threads is per thread
    std::unique_lock lock(m);
    while (true) {
        wake.wait(lock, [&] { return stop || !queue.empty() || momentWanted; });
        if (stop) break;
        if (momentWanted) {
            lock.unlock();
            TakeMoment();
            lock.lock();
            continue;
        }
        running = queue.front();
        queue.pop_front();
        running->state = CommandOutcome::State::Running;
        pause = false;
        const std::string line = running->line;
        lock.unlock();
        Publish(false);
        bool ok = true;
        std::string error;
        try {
            if (!session->Execute(line))
                fmt::print(out,
                           "quit: stop the server (Ctrl-C where it runs) to end the session\n");
        } catch (const std::exception& e) {  // CommandError, and what escaped a command
            ok = false;
            error = e.what();
        }
        std::fflush(out);
        RecordFrames(true);
        Publish(true, ok ? CommandOutcome::State::Done : CommandOutcome::State::Failed, error);
        lock.lock();
    }
    lock.unlock();
    session.reset();
}

void LiveSession::Stepped() {
    bool want = false, due = false;
    {
        std::lock_guard lock(m);
        ++stateSerial;
        want = momentWanted;
        due = Clock::now() - lastPublish >= PublishPeriod;
    }
    if (want) TakeMoment();
    RecordFrames(false);
    if (due) Publish(false);
}

namespace {

/// A copy of a branch's particles and what a frame needs besides.
std::shared_ptr<Moment> MomentOf(const shell::BranchView& b) {
    auto mo = std::make_shared<Moment>();
    mo->particles = b.sim->Particles();
    mo->branch = b.name;
    mo->time = b.sim->Time();
    mo->step = b.sim->StepCount();
    mo->spacing = static_cast<double>(b.c->sim.particles.spacing);
    mo->smoothingRatio = static_cast<double>(b.c->sim.particles.smoothingRatio);
    mo->rhoS = static_cast<double>(b.c->sim.sediment.rhoS);
    mo->gravity = b.c->sim.fluid.gravity;
    return mo;
}

}  // namespace

void LiveSession::RecordFrames(bool all) {
    if (opt.recorder == nullptr) return;
    for (const shell::BranchView& b : session->BranchViews()) {
        if (!all && !b.current) continue;
        const double every = FrameInterval(*b.c);
        if (!(every > 0)) continue;
        const double t = b.sim->Time();
        const double x = t / every;
        if (std::abs(x - std::round(x)) > 1e-6) continue;  // not at a frame time
        const auto seen = recorded.find(b.name);
        if (seen != recorded.end() && seen->second == t) continue;
        opt.recorder->Add(*b.c, MomentOf(b));
        recorded[b.name] = t;
    }
}

void LiveSession::TakeMoment() {
    const auto t0 = Clock::now();
    std::shared_ptr<Moment> mo;
    for (const shell::BranchView& b : session->BranchViews())
        if (b.current) mo = MomentOf(b);
    {
        std::lock_guard lock(m);
        if (mo) moment = mo;
        momentCopyMs = 1e3 * std::chrono::duration<double>(Clock::now() - t0).count();
        momentSerial = stateSerial;
        momentWanted = false;
    }
    changed.notify_all();
}

void LiveSession::Publish(bool all, CommandOutcome::State finished, const std::string& error) {
    // Built on the session's thread, which alone reads the session; swapped in under the lock.
    const std::vector<shell::BranchView> views = session->BranchViews();
    std::map<std::string, std::pair<std::string, std::vector<std::string>>> fresh;
    std::string current;
    for (const shell::BranchView& b : views)
        if (b.current) current = b.name;
    json branches = json::array();
    for (const shell::BranchView& b : views) {
        json changes = json::array();
        for (const KeyChange& k : b.changes)
            changes.push_back({{"path", k.path}, {"before", k.before}, {"after", k.after}});
        const Simulation& sim = *b.sim;
        json j = {{"name", b.name},
                  {"origin", b.origin},
                  {"fromBranch", b.fromBranch},
                  {"fromCheckpoint", b.fromCheckpoint},
                  {"changes", changes},
                  {"current", b.current},
                  {"case", b.c->name},
                  {"time", sim.Time()},
                  {"step", sim.StepCount()},
                  {"dt", Number(static_cast<double>(sim.LastDt()))},
                  {"end", static_cast<double>(b.c->sim.time.end)},
                  {"particles", sim.Particles().Size()},
                  {"fluid", sim.NumFluid()},
                  {"frontReferenceX", static_cast<double>(b.c->sim.diagnostics.frontReferenceX)},
                  {"sediment",
                   b.c->sim.sediment.model != SettlingModelKind::None || sim.SuspendedVolume() > 0},
                  {"hash", nullptr}};
        // Hashes after a command; during a run the running branch's is not known.
        if (all) hashes[b.name] = HashText(sim.StateHash());
        if ((all || !b.current) && hashes.count(b.name)) j["hash"] = hashes[b.name];
        branches.push_back(j);
        if (all) Lines(*b.rows, fresh[b.name].first, fresh[b.name].second);
    }
    json checkpoints = json::array();
    for (const shell::CheckpointView& c : session->CheckpointViews()) {
        checkpoints.push_back({{"name", c.name},
                               {"branch", c.branch},
                               {"file", c.file},
                               {"time", c.time},
                               {"step", c.step},
                               {"hash", HashText(c.stateHash)}});
    }
    std::string keysText;
    if (all) {
        json k = json::array();
        std::map<std::string, const KeyDoc*> docs;
        static const std::vector<KeyDoc> keyDocs = CaseKeys();
        for (const KeyDoc& d : keyDocs) docs[d.path] = &d;
        for (const shell::BranchView& b : views) {
            if (!b.current) continue;
            static const std::regex index(R"(\[[0-9]+\])");
            for (const CaseValue& v : CaseValues(*b.c)) {
                if (v.describesState) continue;
                const auto d = docs.find(std::regex_replace(v.path, index, "[]"));
                k.push_back({{"path", v.path},
                             {"value", v.value},
                             {"unit", v.unit},
                             {"type", d != docs.end() ? d->second->type : ""},
                             {"allowed", d != docs.end() ? d->second->allowed : ""},
                             {"default", d != docs.end() ? d->second->defaultValue : ""},
                             {"description", v.description}});
            }
        }
        keysText = Dump(k);
    }
    if (all) {
        // A branch's plots start where its source's rows leave off: the rows of the branch it
        // was made from (and of that one's source) before its own first row.
        std::map<std::string, std::string> from;
        for (const shell::BranchView& b : views) from[b.name] = b.fromBranch;
        std::map<std::string, std::pair<std::string, std::vector<std::string>>> own = fresh;
        for (auto& [name, f] : fresh) {
            std::string p = from[name];
            for (int depth = 0; depth < 64 && !p.empty() && own.count(p) && p != name; ++depth) {
                const auto& [header, lines] = own[p];
                if (header != f.first || f.second.empty()) break;
                const double first = std::stod(f.second.front());
                std::vector<std::string> before;
                for (const std::string& l : lines)
                    if (std::stod(l) < first) before.push_back(l);
                f.second.insert(f.second.begin(), before.begin(), before.end());
                p = from[p];
            }
        }
    }
    std::lock_guard lock(m);
    if (finished != CommandOutcome::State::Running && running) {
        running->state = finished;
        if (finished == CommandOutcome::State::Failed) running->output += "error: " + error + "\n";
        running.reset();
        ++stateSerial;
        while (history.size() > HistoryLength &&
               history.front()->state != CommandOutcome::State::Queued)
            history.pop_front();
    }
    // Rows: every branch afresh after a command; during a run the current branch's new ones.
    if (all) {
        for (auto it = rows.begin(); it != rows.end();)
            it = fresh.count(it->first) ? std::next(it) : rows.erase(it);
        for (auto& [name, f] : fresh) {
            BranchRows& r = rows[name];
            for (const shell::BranchView& b : views)
                if (b.name == name) r.consumed = b.rows->size();
            if (r.header != f.first || r.lines != f.second) {
                const bool appended = r.header == f.first && r.lines.size() <= f.second.size() &&
                                      std::equal(r.lines.begin(), r.lines.end(), f.second.begin());
                if (!appended) ++r.epoch;
                r.header = f.first;
                r.lines = std::move(f.second);
            }
        }
    } else if (!current.empty()) {
        for (const shell::BranchView& b : views) {
            if (!b.current) continue;
            BranchRows& r = rows[b.name];
            if (r.header.empty() && !b.rows->empty()) r.header = HeaderOf(b.rows->back());
            // The rows since the last publication (lines may hold the source's rows too).
            if (r.consumed > b.rows->size()) r.consumed = 0;
            for (std::size_t k = r.consumed; k < b.rows->size(); ++k)
                if (HeaderOf((*b.rows)[k]) == r.header) r.lines.push_back(LineOf((*b.rows)[k]));
            r.consumed = b.rows->size();
        }
    }
    currentBranch = current;
    for (json& b : branches) {
        const auto r = rows.find(b["name"].get<std::string>());
        b["rows"] = r != rows.end() ? r->second.lines.size() : 0;
        b["rowsEpoch"] = r != rows.end() ? r->second.epoch : 0;
    }
    json console = json::array();
    // The last commands with the end of their output: at most 40 of them, 2 KiB each, so a
    // state stays small for every stream.
    const std::size_t skip = history.size() > 40 ? history.size() - 40 : 0;
    for (std::size_t k = skip; k < history.size(); ++k) {
        const auto& c = history[k];
        std::string output = c->output;
        if (output.size() > 2048) output = "...\n" + output.substr(output.size() - 2044);
        console.push_back(
            {{"id", c->id}, {"line", c->line}, {"state", StateName(c->state)}, {"output", output}});
    }
    ++version;
    json s = {{"mode", "live"},
              {"readOnly", opt.readOnly},
              {"version", version},
              {"current", current},
              {"running", running ? json(running->line) : json(nullptr)},
              {"queued", queue.size()},
              {"branches", branches},
              {"checkpoints", checkpoints},
              {"console", console},
              {"fields", render::DrawableFields()},
              {"colormaps", render::Colormap::Names()},
              {"momentCopyMs", momentCopyMs}};
    state = Dump(s);
    if (all) keys = std::move(keysText);
    lastPublish = Clock::now();
    changed.notify_all();
}

std::string LiveSession::State(std::uint64_t& v) {
    std::lock_guard lock(m);
    v = version;
    return state;
}

std::uint64_t LiveSession::WaitForChange(std::uint64_t seen, std::chrono::milliseconds timeout) {
    std::unique_lock lock(m);
    changed.wait_for(lock, timeout, [&] { return version > seen || stop; });
    return version;
}

std::string LiveSession::Rows(const std::string& branch, std::size_t from) {
    std::lock_guard lock(m);
    const auto it = rows.find(branch.empty() ? currentBranch : branch);
    if (it == rows.end()) {
        if (branch.empty()) return "";
        throw Refused(404, fmt::format("no branch '{}'", branch));
    }
    std::string text = it->second.header + "\n";
    for (std::size_t k = from; k < it->second.lines.size(); ++k) text += it->second.lines[k] + "\n";
    return text;
}

std::shared_ptr<const Moment> LiveSession::Latest(std::chrono::milliseconds wait) {
    std::unique_lock lock(m);
    if (moment && momentSerial == stateSerial) return moment;
    momentWanted = true;
    wake.notify_all();
    const std::uint64_t asked = stateSerial;
    changed.wait_for(lock, wait, [&] { return stop || (!momentWanted && momentSerial >= asked); });
    return moment;
}

std::string LiveSession::Keys() {
    std::lock_guard lock(m);
    return keys;
}

std::uint64_t LiveSession::Submit(const std::string& line) {
    if (opt.readOnly) throw Refused(403, "this server is read-only (--read-only)");
    std::uint64_t id = 0;
    {
        std::lock_guard lock(m);
        if (queue.size() >= opt.maxQueued)
            throw Refused(
                429, fmt::format("{} commands are waiting already; pause, or wait", queue.size()));
        auto c = std::make_shared<CommandOutcome>();
        c->id = id = nextId++;
        c->line = line;
        queue.push_back(c);
        history.push_back(c);
        while (history.size() > HistoryLength &&
               history.front()->state != CommandOutcome::State::Queued)
            history.pop_front();
        ++version;
    }
    wake.notify_all();
    changed.notify_all();
    return id;
}

void LiveSession::Pause() {
    if (opt.readOnly) throw Refused(403, "this server is read-only (--read-only)");
    {
        std::lock_guard lock(m);
        pause = true;
        for (const auto& c : queue) c->state = CommandOutcome::State::Dropped;
        queue.clear();
        ++version;
    }
    changed.notify_all();
}

void LiveSession::Shutdown() {
    {
        std::lock_guard lock(m);
        stop = true;
        pause = true;
    }
    wake.notify_all();
    changed.notify_all();
}

std::string LiveSession::Movie(const std::string& branch, double fps) {
    if (opt.recorder == nullptr) throw Refused(404, "this session draws no movie frames");
    std::string name = branch;
    {
        std::lock_guard lock(m);
        if (name.empty()) name = currentBranch;
        if (rows.count(name) == 0) throw Refused(404, fmt::format("no branch '{}'", name));
    }
    return opt.recorder->Movie(name, fps);
}

CommandOutcome LiveSession::Wait(std::uint64_t id, std::chrono::milliseconds timeout) {
    std::unique_lock lock(m);
    std::shared_ptr<CommandOutcome> c;
    for (const auto& h : history)
        if (h->id == id) c = h;
    if (!c) throw Refused(404, fmt::format("no command {} (or it is too old)", id));
    changed.wait_for(lock, timeout, [&] {
        return stop || (c->state != CommandOutcome::State::Queued &&
                        c->state != CommandOutcome::State::Running);
    });
    return *c;
}

}  // namespace nigori::serve

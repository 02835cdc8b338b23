#include "serve/frame_service.h"

#include <fmt/format.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <future>

#include "render/png_io.h"

namespace nigori::serve {

namespace {

/// Every option of a frame, as text: equal for equal frames.
std::string Key(const render::FrameOptions& o) {
    return fmt::format(
        "{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}", o.width, o.height, o.field,
        static_cast<int>(o.style), o.colormap,
        o.view ? fmt::format("{},{},{},{}", o.view->x0, o.view->x1, o.view->y0, o.view->y1) : "",
        o.range ? fmt::format("{},{}", o.range->lo, o.range->hi) : "", o.spacing, o.smoothingRatio,
        o.depositScale, o.porosity, o.timeDecimals);
}

}  // namespace

FrameService::FrameService(std::size_t maxWaiting_) : maxWaiting(maxWaiting_) {
    worker = std::thread([this] { Work(); });
}

FrameService::~FrameService() {
    {
        std::lock_guard lock(m);
        stop = true;
    }
    wake.notify_all();
    worker.join();
}

void FrameService::Work() {
    // Below the simulation's threads (SCHED_IDLE: a waking simulation thread takes the core at
    // once, where nice 10 left it waiting at its barriers and cost 17 % of the stepping rate);
    // llvmpipe's threads, started from here, inherit it.
    sched_param idle{};
    idle.sched_priority = 0;
    if (sched_setscheduler(static_cast<pid_t>(syscall(SYS_gettid)), SCHED_IDLE, &idle) != 0)
        setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 19);
    std::unique_ptr<render::FrameRenderer> renderer;
    try {
        renderer = std::make_unique<render::FrameRenderer>();
    } catch (const std::exception& e) {
        failure = e.what();
    }
    std::unique_lock lock(m);
    while (true) {
        wake.wait(lock, [&] { return stop || !jobs.empty(); });
        if (stop && jobs.empty()) break;
        auto job = std::move(jobs.front());
        jobs.pop_front();
        lock.unlock();
        job(renderer.get());
        lock.lock();
    }
}

RenderedFrame FrameService::Render(const std::shared_ptr<const Moment>& moment,
                                   render::FrameOptions options) {
    if (!(options.spacing > 0)) options.spacing = moment->spacing;
    options.smoothingRatio = moment->smoothingRatio;
    std::promise<RenderedFrame> done;
    std::future<RenderedFrame> result = done.get_future();
    {
        std::lock_guard lock(m);
        if (jobs.size() >= maxWaiting)
            throw Refused(503, "too many frames are waiting to be drawn; ask again later");
        jobs.push_back([&, moment](render::FrameRenderer* r) {
            try {
                if (r == nullptr) throw std::runtime_error("cannot draw frames: " + failure);
                const std::string key = Key(options);
                if (moment == lastMoment && key == lastKey) {
                    RenderedFrame f = last;
                    f.cached = true;
                    done.set_value(std::move(f));
                    return;
                }
                using Clock = std::chrono::steady_clock;
                const auto t0 = Clock::now();
                const render::Image img = r->Render(moment->particles, moment->time, options);
                const auto t1 = Clock::now();
                RenderedFrame f;
                f.png = render::EncodePng(img);
                f.geometry = r->Geometry();
                f.width = img.width;
                f.height = img.height;
                f.drawSeconds = std::chrono::duration<double>(t1 - t0).count();
                f.pngSeconds = std::chrono::duration<double>(Clock::now() - t1).count();
                lastMoment = moment;
                lastKey = key;
                last = f;
                done.set_value(std::move(f));
            } catch (...) {
                done.set_exception(std::current_exception());
            }
        });
    }
    wake.notify_all();
    return result.get();
}

}  // namespace nigori::serve

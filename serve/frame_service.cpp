#include "serve/frame_service.h"

#include <chrono>
#include <future>

#include "render/png_io.h"

namespace nigori::serve {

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
                const auto t0 = std::chrono::steady_clock::now();
                const render::Image img = r->Render(moment->particles, moment->time, options);
                RenderedFrame f;
                f.png = render::EncodePng(img);
                f.geometry = r->Geometry();
                f.width = img.width;
                f.height = img.height;
                f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
                                .count();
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

#include "host/training/sample_loader.h"

#include <chrono>

#include "host/shaders/host_shaders.h"

namespace uniplane::host::training {

SampleLoader::SampleLoader(const vk::ContextOptions& device, const SynthSampleOptions& options,
                           std::function<SampleRequest(int64_t)> request, int64_t first, int prefetch,
                           std::vector<TrainableScene> real)
    : options_(options),
      real_(std::move(real)),
      request_(std::move(request)),
      prefetch_(prefetch < 1 ? 1 : prefetch),
      thread_(&SampleLoader::run, this, device, first) {}

SampleLoader::~SampleLoader() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void SampleLoader::run(vk::ContextOptions device, int64_t first) {
  try {
    device.profile = false;
    vk::Context ctx(host::with_host_shaders(device));
    for (int64_t i = first;; ++i) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return stop_ || int(ready_.size()) < prefetch_; });
        if (stop_) return;
      }
      const SampleRequest r = request_(i);
      FragmentSample s = r.real_scene >= 0
                             ? make_real_sample(ctx, options_, real_.at(size_t(r.real_scene)), r.sample_seed)
                             : make_synth_sample(ctx, options_, r.scene_seed, r.sample_seed, r.count, 1);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ready_.push_back(std::move(s));
      }
      changed_.notify_all();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
    changed_.notify_all();
  }
}

FragmentSample SampleLoader::next() {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !ready_.empty() || error_; });
  waited_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (ready_.empty()) std::rethrow_exception(error_);
  FragmentSample s = std::move(ready_.front());
  ready_.pop_front();
  lock.unlock();
  changed_.notify_all();
  return s;
}

}  // namespace uniplane::host::training

// Training samples made ahead on a background thread with its own vk::Context (rendering, depth fusion
// and scene generation there), so the training device does not wait on them: sample i is made while
// step i − 1 trains. Samples come out in index order and are a pure function of their index (the
// request function), so a resumed run that starts at index k sees what the first run saw from k on.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

#include "engine/vk/context.h"
#include "host/training/synth_samples.h"
#include "host/training/train_config.h"

namespace uniplane::host::training {

struct SampleRequest {
  uint64_t scene_seed = 0, sample_seed = 0;
  int count = 1;        // consecutive fragments (2: a tracking pair)
  int real_scene = -1;  // >= 0: a fragment of this real scene (index into the loader's real scenes)
};

class SampleLoader {
 public:
  // Starts the thread at sample index `first`, keeping up to `prefetch` (>= 1) samples ready.
  // `real`: the planned real scenes SampleRequest::real_scene indexes (plan_trainable_scene).
  SampleLoader(const vk::ContextOptions& device, const SynthSampleOptions& options,
               std::function<SampleRequest(int64_t)> request, int64_t first, int prefetch = 2,
               std::vector<TrainableScene> real = {});
  ~SampleLoader();
  SampleLoader(const SampleLoader&) = delete;
  SampleLoader& operator=(const SampleLoader&) = delete;

  // The next sample in index order; blocks until it is ready. Rethrows the thread's error (e.g. a scene
  // that gives no fragment, named in the message).
  FragmentSample next();
  // Milliseconds next() spent waiting so far (the device idle on data).
  double waited_ms() const { return waited_ms_; }

 private:
  void run(vk::ContextOptions device, int64_t first);

  SynthSampleOptions options_;
  std::vector<TrainableScene> real_;
  std::function<SampleRequest(int64_t)> request_;
  int prefetch_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<FragmentSample> ready_;
  std::exception_ptr error_;
  bool stop_ = false;
  double waited_ms_ = 0;
  std::thread thread_;  // last: starts after every member above is constructed
};

}  // namespace uniplane::host::training

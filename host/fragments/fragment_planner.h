// Keyframe selection and fragment grouping one frame at a time, so a whole video (plan_fragments) and a
// stream of frames (the library API, host/api) cut fragments by the same code.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

#include "host/fragments/fragment_config.h"
#include "host/fragments/fragments.h"
#include "host/fragments/keyframes.h"

namespace uniplane::host {

class FragmentPlanner {
 public:
  // Validates the config (Error naming the field).
  explicit FragmentPlanner(const FragmentConfig& config);

  struct Offer {
    bool keyframe = false;
    std::vector<size_t> completed;  // a group of views_per_fragment keyframes that this frame completed
  };
  // The next frame of the video (`index`: its position, any increasing numbering). Keyframe selection
  // compares only angles and distances between poses, so it gives the same keyframes in any rigidly moved
  // world frame.
  Offer offer(size_t index, const Eigen::Matrix4d& camera_to_world);
  // The keyframes of the unfinished group (fewer than views_per_fragment), handed over and cleared.
  std::vector<size_t> take_tail();
  const std::vector<size_t>& pending() const { return group_; }

 private:
  FragmentConfig config_;
  KeyframeSelector selector_;
  std::vector<size_t> group_;
};

// A fragment of the given keyframes (`views[k]` is the view of `frames[k]`): frustum union and volume
// placement (PlanarRecon's), partial when fewer than views_per_fragment.
Fragment make_fragment(int id, std::vector<size_t> frames, const std::vector<CameraView>& views,
                       const FragmentConfig& config);

}  // namespace uniplane::host

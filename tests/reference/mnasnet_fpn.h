// Double-precision reference of the MNASNet + FPN backbone (host/backbone/mnasnet_fpn.h), rebuilt from
// the structure in that header and the parameters by name (not from the GPU module's objects), so a
// wrong wiring, stride, residual or FPN connection on either side shows up as a mismatch.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "host/backbone/mnasnet_fpn_config.h"

namespace uniplane::ref {

struct FpnMaps {
  std::vector<double> values;
  int64_t h = 0, w = 0, c = 0;
};

struct MnasFpnResult {
  FpnMaps fine, mid, coarse;
};

// One batch norm's batch statistics in a training forward: over count = N H W rows, var biased.
struct BatchStats {
  std::vector<double> mean, var;
  int64_t count = 0;
};

// x n x height x width x 3; params (and buffers) by their documented names (weights Cout x k x k x
// Cin/groups). training: every batch norm normalises with its batch statistics (biased variance, eps
// 1e-5), recorded by norm name ("conv0.1") in *batch_stats when given; else with running_mean /
// running_var from params.
MnasFpnResult mnasnet_fpn(const backbone::MnasFpnConfig& config,
                          const std::map<std::string, std::vector<double>>& params,
                          const std::vector<double>& x, int64_t n, bool training = false,
                          std::map<std::string, BatchStats>* batch_stats = nullptr);

}  // namespace uniplane::ref

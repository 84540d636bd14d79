// Hungarian matching of one fragment's plane predictions to its GT planes (Mask2Former's matcher, with
// TrackFormer's track queries): the cost of match_cost.h, forced pairs, then solve_assignment on the rest.
// The training loop calls it once per decoder layer (deep supervision), each layer with its own matching.
//
// Tracking (TrackFormer): a track query whose GT plane is still present in this fragment is forced to that
// plane (listed in `forced`); a track query whose plane vanished, and false-positive track padding, are
// listed in `excluded_queries` and stay unmatched (their target is "no plane"); the remaining GT planes are
// matched among the remaining queries by the solver. When fewer queries remain than GT planes, the GT
// planes the solver leaves out get no query (−1).
#pragma once

#include <span>
#include <utility>
#include <vector>

#include "host/training/match_cost.h"

namespace uniplane::host::training {

struct MatchOptions {
  MatchCostOptions cost;
  std::vector<std::pair<int, int>> forced;  // (query, gt) pairs fixed before the solve
  std::vector<int> excluded_queries;        // queries the solver never assigns
};

struct Match {
  std::vector<int> query_of_gt;  // Ngt entries: the matched query of each GT plane, or −1
  std::vector<int> gt_of_query;  // Nq entries: the matched GT plane of each query, or −1 (no plane)
  std::vector<double> cost;      // the Nq x Ngt cost matrix (row-major) the matching minimised
  double total_cost = 0;         // Σ cost over matched pairs, forced pairs included
};

// Matches on a given Nq x Ngt cost matrix (finite or +inf entries). Throws uniplane::Error for a forced pair
// or excluded query out of range, a query or GT plane in two forced pairs, a query both forced and
// excluded, or a forced pair of +inf cost; and, from the solver, when the free part has no feasible
// assignment.
Match match_with_cost(std::vector<double> cost, int num_queries, int num_gt,
                      std::span<const std::pair<int, int>> forced, std::span<const int> excluded_queries);

// match_cost(in, options.cost) followed by match_with_cost.
Match match(const MatchInputs& in, const MatchOptions& options = {});

}  // namespace uniplane::host::training

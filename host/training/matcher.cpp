#include "host/training/matcher.h"

#include <cmath>
#include <string>

#include "engine/util/error.h"
#include "host/training/hungarian.h"

namespace uniplane::host::training {

Match match_with_cost(std::vector<double> cost, int num_queries, int num_gt,
                      std::span<const std::pair<int, int>> forced, std::span<const int> excluded_queries) {
  if (num_queries < 0 || num_gt < 0 || cost.size() != size_t(num_queries) * size_t(num_gt)) {
    throw Error("match: the cost matrix has " + std::to_string(cost.size()) + " entries, " +
                std::to_string(num_queries) + " queries x " + std::to_string(num_gt) + " GT planes expected");
  }
  Match out;
  out.query_of_gt.assign(size_t(num_gt), -1);
  out.gt_of_query.assign(size_t(num_queries), -1);
  std::vector<char> query_taken(size_t(num_queries), 0);

  for (const auto& [q, g] : forced) {
    const std::string pair = "forced pair (query " + std::to_string(q) + ", gt " + std::to_string(g) + ")";
    if (q < 0 || q >= num_queries || g < 0 || g >= num_gt) {
      throw Error("match: " + pair + " is outside " + std::to_string(num_queries) + " queries x " +
                  std::to_string(num_gt) + " GT planes");
    }
    if (out.gt_of_query[size_t(q)] >= 0) throw Error("match: " + pair + ": the query is already forced");
    if (out.query_of_gt[size_t(g)] >= 0) throw Error("match: " + pair + ": the GT plane is already forced");
    const double c = cost[size_t(q) * num_gt + g];
    if (!(std::abs(c) <= max_assignment_cost)) {
      throw Error("match: " + pair + " has cost " + std::to_string(c) +
                  "; a forced pair must have a finite cost");
    }
    out.gt_of_query[size_t(q)] = g;
    out.query_of_gt[size_t(g)] = q;
    query_taken[size_t(q)] = 1;
    out.total_cost += c;
  }
  for (int q : excluded_queries) {
    if (q < 0 || q >= num_queries) {
      throw Error("match: excluded query " + std::to_string(q) + " is outside 0 .. " +
                  std::to_string(num_queries - 1));
    }
    if (out.gt_of_query[size_t(q)] >= 0) {
      throw Error("match: query " + std::to_string(q) + " is both forced and excluded");
    }
    query_taken[size_t(q)] = 1;
  }

  // The free queries x the free GT planes go through the solver.
  std::vector<int> free_q, free_g;
  for (int q = 0; q < num_queries; ++q) {
    if (!query_taken[size_t(q)]) free_q.push_back(q);
  }
  for (int g = 0; g < num_gt; ++g) {
    if (out.query_of_gt[size_t(g)] < 0) free_g.push_back(g);
  }
  std::vector<double> sub(free_q.size() * free_g.size());
  for (size_t a = 0; a < free_q.size(); ++a) {
    for (size_t b = 0; b < free_g.size(); ++b) {
      sub[a * free_g.size() + b] = cost[size_t(free_q[a]) * num_gt + free_g[b]];
    }
  }
  const Assignment solved = solve_assignment(sub, int(free_q.size()), int(free_g.size()));
  for (size_t a = 0; a < free_q.size(); ++a) {
    const int b = solved.col_of_row[a];
    if (b < 0) continue;
    out.gt_of_query[size_t(free_q[a])] = free_g[size_t(b)];
    out.query_of_gt[size_t(free_g[size_t(b)])] = free_q[a];
  }
  out.total_cost += solved.cost;
  out.cost = std::move(cost);
  return out;
}

Match match(const MatchInputs& in, const MatchOptions& options) {
  return match_with_cost(match_cost(in, options.cost), in.num_queries, in.num_gt, options.forced,
                         options.excluded_queries);
}

}  // namespace uniplane::host::training

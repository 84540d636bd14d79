#include "host/eval/segmentation_metrics.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "engine/util/error.h"
#include "host/eval/nearest_neighbors.h"

namespace uniplane::host {

namespace {

// Dense indices 0..K-1 for the distinct labels, in ascending label order (deterministic).
std::vector<uint32_t> compact(const std::vector<int>& labels, size_t& count) {
  std::vector<int> distinct(labels);
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  std::unordered_map<int, uint32_t> index;
  for (size_t i = 0; i < distinct.size(); ++i) index[distinct[i]] = uint32_t(i);
  std::vector<uint32_t> out(labels.size());
  for (size_t i = 0; i < labels.size(); ++i) out[i] = index[labels[i]];
  count = distinct.size();
  return out;
}

uint64_t pairs(uint64_t n) {
  return n * (n - 1) / 2;
}  // n >= 1 or n = 0

}  // namespace

SegmentationMetrics segmentation_metrics(const std::vector<int>& gt, const std::vector<int>& pred) {
  if (gt.size() != pred.size())
    throw Error("segmentation_metrics: " + std::to_string(gt.size()) + " GT labels but " +
                std::to_string(pred.size()) + " predicted labels");
  if (gt.empty()) throw Error("segmentation_metrics: no labelled vertices");
  SegmentationMetrics m;
  const std::vector<uint32_t> g = compact(gt, m.gt_segments), p = compact(pred, m.pred_segments);
  const uint64_t n = gt.size();
  m.vertices = n;

  // Contingency table n_ij (only the non-empty cells) and the marginals a_i (GT) and b_j (pred).
  std::unordered_map<uint64_t, uint64_t> cells;
  std::vector<uint64_t> a(m.gt_segments, 0), b(m.pred_segments, 0);
  for (size_t k = 0; k < n; ++k) {
    ++cells[(uint64_t(g[k]) << 32) | p[k]];
    ++a[g[k]];
    ++b[p[k]];
  }
  std::vector<std::pair<uint64_t, uint64_t>> table(cells.begin(), cells.end());
  std::sort(table.begin(), table.end());  // fixed summation order

  // VOI: H(G|P) = -sum p_ij log2(p_ij / p_j), H(P|G) = -sum p_ij log2(p_ij / p_i).
  const double N = double(n);
  for (const auto& [key, nij] : table) {
    const uint32_t i = uint32_t(key >> 32), j = uint32_t(key & 0xFFFFFFFFu);
    const double pij = double(nij) / N;
    m.h_gt_given_pred -= pij * std::log2(double(nij) / double(b[j]));
    m.h_pred_given_gt -= pij * std::log2(double(nij) / double(a[i]));
  }
  m.h_gt_given_pred = std::max(0.0, m.h_gt_given_pred);  // -0.0 and rounding dust
  m.h_pred_given_gt = std::max(0.0, m.h_pred_given_gt);
  m.voi = m.h_gt_given_pred + m.h_pred_given_gt;

  // RI: agreeing pairs = all pairs + 2 * same-in-both - same-in-G - same-in-P (exact integers).
  uint64_t same_both = 0, same_g = 0, same_p = 0;
  for (const auto& cell : table) same_both += pairs(cell.second);
  for (uint64_t x : a) same_g += pairs(x);
  for (uint64_t x : b) same_p += pairs(x);
  const uint64_t total = pairs(n);
  m.ri = total == 0 ? 1.0 : double((total + 2 * same_both) - (same_g + same_p)) / double(total);

  // SC: size-weighted best IoU of every segment against the other labeling, both directions.
  std::vector<double> best_g(m.gt_segments, 0.0), best_p(m.pred_segments, 0.0);
  for (const auto& [key, nij] : table) {
    const uint32_t i = uint32_t(key >> 32), j = uint32_t(key & 0xFFFFFFFFu);
    const double iou = double(nij) / double(a[i] + b[j] - nij);
    best_g[i] = std::max(best_g[i], iou);
    best_p[j] = std::max(best_p[j], iou);
  }
  for (size_t i = 0; i < a.size(); ++i) m.sc_gt += double(a[i]) * best_g[i];
  for (size_t j = 0; j < b.size(); ++j) m.sc_pred += double(b[j]) * best_p[j];
  m.sc_gt /= N;
  m.sc_pred /= N;
  m.sc = 0.5 * (m.sc_gt + m.sc_pred);
  return m;
}

std::vector<int> transfer_labels(const std::vector<Eigen::Vector3d>& gt_vertices,
                                 const std::vector<Eigen::Vector3d>& pred_vertices,
                                 const std::vector<int>& pred_labels, unsigned threads) {
  if (pred_labels.size() != pred_vertices.size())
    throw Error("transfer_labels: " + std::to_string(pred_labels.size()) + " labels for " +
                std::to_string(pred_vertices.size()) + " predicted vertices");
  const PointIndex index(pred_vertices);
  std::vector<int> out(gt_vertices.size());  // int, not PlanarRecon's uint8 (which wraps ids > 255)
  constexpr size_t kTies = 8;                // enough for the duplicates where several planes meet
  parallel_ranges(gt_vertices.size(), threads, [&](size_t begin, size_t end) {
    std::vector<size_t> idx;
    std::vector<double> d2;
    for (size_t v = begin; v < end; ++v) {
      index.knn(gt_vertices[v], kTies, idx, d2);
      size_t pick = idx[0];
      for (size_t k = 0; k < idx.size() && d2[k] == d2[0]; ++k) {
        if (idx[k] == v) {
          pick = v;
          break;
        }
        pick = std::min(pick, idx[k]);
      }
      out[v] = pred_labels[pick];
    }
  });
  return out;
}

}  // namespace uniplane::host

#include "host/eval/nearest_neighbors.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include "engine/util/error.h"

namespace uniplane::host {

namespace {

// nanoflann's dataset adaptor over our point vector.
struct Cloud {
  std::vector<Eigen::Vector3d> points;
  size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return points[i][long(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;  // let nanoflann compute it
  }
};

using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, size_t>;

}  // namespace

struct PointIndex::Impl {
  Cloud cloud;
  std::unique_ptr<Tree> tree;
};

PointIndex::PointIndex(std::vector<Eigen::Vector3d> points) : impl_(std::make_unique<Impl>()) {
  if (points.empty()) throw Error("PointIndex: no points to index");
  impl_->cloud.points = std::move(points);
  impl_->tree = std::make_unique<Tree>(3, impl_->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
}

PointIndex::~PointIndex() = default;

size_t PointIndex::size() const {
  return impl_->cloud.points.size();
}

const std::vector<Eigen::Vector3d>& PointIndex::points() const {
  return impl_->cloud.points;
}

void PointIndex::knn(const Eigen::Vector3d& query, size_t k, std::vector<size_t>& indices,
                     std::vector<double>& dist2) const {
  k = std::min(k, size());
  indices.resize(k);
  dist2.resize(k);
  const size_t found = impl_->tree->knnSearch(query.data(), k, indices.data(), dist2.data());
  indices.resize(found);
  dist2.resize(found);
}

std::vector<double> PointIndex::nearest_distances(const std::vector<Eigen::Vector3d>& queries,
                                                  unsigned threads) const {
  std::vector<double> out(queries.size());
  parallel_ranges(queries.size(), threads, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      size_t index = 0;
      double d2 = 0.0;
      impl_->tree->knnSearch(queries[i].data(), 1, &index, &d2);
      out[i] = std::sqrt(d2);
    }
  });
  return out;
}

void parallel_ranges(size_t n, unsigned threads, const std::function<void(size_t, size_t)>& body) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  const size_t chunks = std::min<size_t>(threads, std::max<size_t>(1, n / 4096));
  if (chunks <= 1) {
    body(0, n);
    return;
  }
  std::vector<std::thread> pool;
  std::exception_ptr failure;
  std::mutex failure_mutex;
  for (size_t c = 0; c < chunks; ++c)
    pool.emplace_back([&, c] {
      try {
        body(n * c / chunks, n * (c + 1) / chunks);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
    });
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace uniplane::host

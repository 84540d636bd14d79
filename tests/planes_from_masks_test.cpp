// Planes from decoder masks (host/planes/planes_from_masks.h) on synthetic fragments of known planes:
// accuracy of the robust fit under prediction outliers and mask leaks (beside a plain position PCA),
// claims by the higher logit before the size test, the probability and size thresholds, empty inputs,
// and clear errors for non-finite or mis-sized inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/util/error.h"
#include "host/planes/planes_from_masks.h"
#include "tests/support/synthetic_mask_planes.h"

namespace uniplane {
namespace {

using Eigen::Vector3d;

test::SyntheticPlane make_plane(Vector3d n, double d_through_point_or_offset, Vector3d centre, Vector3d u,
                                double hu, double hv) {
  test::SyntheticPlane p;
  p.normal = n.normalized();
  p.offset = d_through_point_or_offset;
  p.centre = centre - (p.normal.dot(centre) + p.offset) * p.normal;
  p.u_axis = u;
  p.half_u = hu;
  p.half_v = hv;
  return p;
}

// Floor, a wall, a table top off the voxel lattice, and a ramp tilted 25° about a skew axis.
std::vector<test::SyntheticPlane> four_planes() {
  const Vector3d ramp_n = Vector3d(std::sin(0.436) * 0.6, std::sin(0.436) * 0.8, std::cos(0.436));
  return {
      make_plane({0, 0, 1}, 0.013, {1.0, 1.0, 0}, {1, 0, 0}, 0.9, 0.9),
      make_plane({0, -1, 0}, 2.21, {1.0, 2.21, 1.0}, {1, 0, 0}, 0.9, 0.7),
      make_plane({0, 0, 1}, -0.737, {0.6, 0.7, 0.737}, {1, 0.3, 0}, 0.35, 0.25),
      make_plane(ramp_n, -ramp_n.dot(Vector3d(2.0, 0.8, 1.3)), {2.0, 0.8, 1.3}, {1, -0.5, 0.2}, 0.5, 0.4)};
}

// The recovered plane nearest in geometry to GT plane k (sign-insensitive angle).
void expect_close(const host::MaskPlane& p, const test::SyntheticPlane& gt, double max_deg, double max_m,
                  const std::string& what) {
  const double s = p.normal.dot(gt.normal) >= 0 ? 1.0 : -1.0;
  EXPECT_LT(test::angle_deg(s * p.normal, gt.normal), max_deg) << what;
  EXPECT_LT(std::abs(s * p.offset - gt.offset), max_m) << what;
}

TEST(PlanesFromMasks, RecoversFourNoisyPlanesWithOutliers) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    test::SyntheticMaskOptions o;
    o.seed = seed;
    o.outlier_fraction = seed == 3 ? 0.2 : 0.12;
    const auto planes = four_planes();
    const auto frag = test::make_synthetic_mask_fragment(planes, o);
    const auto out = host::planes_from_masks(frag.input);
    ASSERT_EQ(out.planes.size(), planes.size()) << "seed " << seed;
    for (size_t k = 0; k < planes.size(); ++k) {
      const auto& p = out.planes[k];
      EXPECT_EQ(p.query, int(k));
      EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
      expect_close(p, planes[k], 2.0, 0.02, "seed " + std::to_string(seed) + " plane " + std::to_string(k));
      // The centre: median of the votes, on the plane, near the voxels' centroid.
      EXPECT_LT((p.center - frag.centroids[k]).norm(), 0.04) << k;
      EXPECT_NEAR(p.normal.dot(p.center) + p.offset, 0.0, 1e-9);
      EXPECT_GT(p.score, 0.8);
      EXPECT_LE(p.score, 0.9 + 1e-6);
      EXPECT_EQ(p.embedding.size(), 4u);
      EXPECT_EQ(p.voxels.size(), p.voxel_positions.size());
      EXPECT_GT(p.inliers, int64_t(0.7 * double(p.voxels.size())));
      EXPECT_LT(p.inliers, int64_t(p.voxels.size()));  // some outliers got zero weight
      for (size_t i = 0; i < p.voxels.size(); ++i) EXPECT_EQ(out.voxel_plane[size_t(p.voxels[i])], int(k));
    }
  }
}

// Mask leaks (15% off-plane voxels in the mask) and a one-sided occupancy band: the robust fit stays
// within tolerance, the position PCA the method replaces does not.
TEST(PlanesFromMasks, RobustFitBeatsPositionPcaOnLeaksAndOneSidedBand) {
  const Vector3d n = Vector3d(0.3, -0.2, 1.0).normalized();
  const auto gt = make_plane(n, -n.dot(Vector3d(1, 1, 0.5)), {1, 1, 0.5}, {1, 0, 0}, 0.8, 0.6);
  test::SyntheticMaskOptions o;
  o.seed = 11;
  o.clutter_fraction = 0.15;
  o.outlier_fraction = 0.1;
  const auto frag = test::make_synthetic_mask_fragment({gt}, o);
  const auto robust = host::planes_from_masks(frag.input);
  host::PlanesFromMasksOptions pca;
  pca.method = host::PlaneFitMethod::pca_positions;
  const auto plain = host::planes_from_masks(frag.input, pca);
  ASSERT_EQ(robust.planes.size(), 1u);
  ASSERT_EQ(plain.planes.size(), 1u);
  expect_close(robust.planes[0], gt, 2.0, 0.02, "robust");
  const auto& p = plain.planes[0];
  const double s = p.normal.dot(gt.normal) >= 0 ? 1.0 : -1.0;
  const double pca_deg = test::angle_deg(s * p.normal, gt.normal);
  const double pca_m = std::abs(s * p.offset - gt.offset);
  EXPECT_TRUE(pca_deg > 2.0 || pca_m > 0.02) << "PCA " << pca_deg << " deg, " << pca_m << " m";
}

// Plain fit on the same data without outliers: exact-ish, and PCA's band bias shows even then.
TEST(PlanesFromMasks, ExactPredictionsGiveTheExactPlane) {
  const Vector3d n = Vector3d(-0.1, 0.4, 1.0).normalized();
  const auto gt = make_plane(n, -n.dot(Vector3d(0.3, 0.2, 0.61)), {0.3, 0.2, 0.61}, {0, 1, 0}, 0.5, 0.5);
  test::SyntheticMaskOptions o;
  o.outlier_fraction = 0;
  o.normal_noise = 0;
  o.offset_noise_m = 0;
  o.centre_noise_m = 0;
  const auto frag = test::make_synthetic_mask_fragment({gt}, o);
  const auto out = host::planes_from_masks(frag.input);
  ASSERT_EQ(out.planes.size(), 1u);
  expect_close(out.planes[0], gt, 1e-3, 1e-5, "exact");
  EXPECT_EQ(out.planes[0].inliers, int64_t(out.planes[0].voxels.size()));
  EXPECT_LT(out.planes[0].residual_rms_m, 1e-5);
}

host::MaskPlaneInput line_of_voxels(size_t n) {
  host::MaskPlaneInput in;
  in.voxel_size_m = 0.04;
  for (size_t i = 0; i < n; ++i) {
    in.positions.push_back(Vector3d(0.04 * double(i % 7), 0.04 * double(i / 7), 0.0));
    in.occupancy.push_back(1.0f);
    in.normal.insert(in.normal.end(), {0.0f, 0.0f, 1.0f});
    in.offset.push_back(0.0f);
    in.center.insert(in.center.end(), {0.0f, 0.0f, 0.0f});
  }
  in.embedding_channels = 2;
  return in;
}

std::vector<float> logits_on(size_t n, size_t begin, size_t end, float inside, float outside = -5.0f) {
  std::vector<float> l(n, outside);
  for (size_t i = begin; i < end; ++i) l[i] = inside;
  return l;
}

// Query A holds voxels [0, 20) at logit 2, query B [8, 30) at 3: B wins [8, 20). A is left with 8 < 10
// voxels and is dropped (claims come before the size test); its lost voxels are not handed back.
TEST(PlanesFromMasks, ClaimsGoToTheHigherLogitBeforeTheSizeTest) {
  auto in = line_of_voxels(40);
  test::add_query(in, 0.9f, logits_on(40, 0, 20, 2.0f), {1, 2}, -1);
  test::add_query(in, 0.8f, logits_on(40, 8, 30, 3.0f), {3, 4}, 7);
  auto out = host::planes_from_masks(in);
  ASSERT_EQ(out.planes.size(), 1u);
  EXPECT_EQ(out.planes[0].query, 1);
  EXPECT_EQ(out.planes[0].track_id, 7);
  EXPECT_EQ(out.planes[0].embedding, (std::vector<float>{3, 4}));
  EXPECT_EQ(out.planes[0].voxels.size(), 22u);
  EXPECT_EQ(out.planes[0].voxels.front(), 8);
  for (size_t j = 0; j < 40; ++j) EXPECT_EQ(out.voxel_plane[j], (j >= 8 && j < 30) ? 0 : -1) << j;

  // With min_voxels 8 A survives with exactly its unclaimed voxels.
  host::PlanesFromMasksOptions o;
  o.min_voxels = 8;
  out = host::planes_from_masks(in, o);
  ASSERT_EQ(out.planes.size(), 2u);
  EXPECT_EQ(out.planes[0].voxels.size(), 8u);
  EXPECT_EQ(out.planes[1].voxels.size(), 22u);
  // Swapping the logits swaps the winner of the shared voxels.
  in.mask_logits = logits_on(40, 0, 20, 3.0f);
  const auto b = logits_on(40, 8, 30, 2.0f);
  in.mask_logits.insert(in.mask_logits.end(), b.begin(), b.end());
  out = host::planes_from_masks(in, o);
  ASSERT_EQ(out.planes.size(), 2u);
  EXPECT_EQ(out.planes[0].voxels.size(), 20u);
  EXPECT_EQ(out.planes[1].voxels.size(), 10u);
}

TEST(PlanesFromMasks, ProbabilityAndSizeThresholds) {
  auto in = line_of_voxels(60);
  test::add_query(in, 0.5f, logits_on(60, 0, 20, 5.0f), {0, 0});    // probability not above 0.5
  test::add_query(in, 0.51f, logits_on(60, 20, 30, 5.0f), {0, 0});  // exactly min_voxels = 10
  test::add_query(in, 0.99f, logits_on(60, 30, 39, 5.0f), {0, 0});  // 9 voxels
  // sigmoid(0) = 0.5 is not inside the mask: only the 10 voxels at logit 0.1 count.
  auto l = logits_on(60, 39, 49, 0.1f);
  for (size_t i = 49; i < 60; ++i) l[i] = 0.0f;
  test::add_query(in, 0.7f, l, {0, 0});
  const auto out = host::planes_from_masks(in);
  ASSERT_EQ(out.planes.size(), 2u);
  EXPECT_EQ(out.planes[0].query, 1);
  EXPECT_EQ(out.planes[0].voxels.size(), 10u);
  EXPECT_EQ(out.planes[1].query, 3);
  EXPECT_EQ(out.planes[1].voxels.size(), 10u);
  // The low-probability query's mask claims nothing, even where it would win.
  for (size_t j = 0; j < 20; ++j) EXPECT_EQ(out.voxel_plane[j], -1);
  // Raising min_voxels drops both; lowering the plane threshold admits query 0.
  host::PlanesFromMasksOptions o;
  o.min_voxels = 11;
  EXPECT_TRUE(host::planes_from_masks(in, o).planes.empty());
  o.min_voxels = 10;
  o.plane_probability_threshold = 0.4;
  EXPECT_EQ(host::planes_from_masks(in, o).planes.size(), 3u);
}

TEST(PlanesFromMasks, EmptyInputsGiveNoPlanes) {
  host::MaskPlaneInput none;
  auto out = host::planes_from_masks(none);
  EXPECT_TRUE(out.planes.empty());
  EXPECT_TRUE(out.voxel_plane.empty());
  auto no_voxels = line_of_voxels(0);
  test::add_query(no_voxels, 0.9f, {}, {1, 2});
  EXPECT_TRUE(host::planes_from_masks(no_voxels).planes.empty());
  const auto no_queries = line_of_voxels(12);
  out = host::planes_from_masks(no_queries);
  EXPECT_TRUE(out.planes.empty());
  EXPECT_EQ(out.voxel_plane, std::vector<int>(12, -1));
}

std::string error_of(const host::MaskPlaneInput& in, const host::PlanesFromMasksOptions& o = {}) {
  try {
    host::planes_from_masks(in, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PlanesFromMasks, BadInputsNameTheField) {
  auto base = line_of_voxels(20);
  test::add_query(base, 0.9f, logits_on(20, 0, 20, 3.0f), {1, 2});
  ASSERT_EQ(host::planes_from_masks(base).planes.size(), 1u);
  const float nan = std::nanf("");
  const float inf = std::numeric_limits<float>::infinity();
  struct Case {
    const char* field;
    void (*poison)(host::MaskPlaneInput&, float);
  };
  const Case cases[] = {
      {"positions[3]", [](host::MaskPlaneInput& in, float v) { in.positions[3].y() = double(v); }},
      {"occupancy[5]", [](host::MaskPlaneInput& in, float v) { in.occupancy[5] = v; }},
      {"normal[7]", [](host::MaskPlaneInput& in, float v) { in.normal[7] = v; }},
      {"offset[2]", [](host::MaskPlaneInput& in, float v) { in.offset[2] = v; }},
      {"center[11]", [](host::MaskPlaneInput& in, float v) { in.center[11] = v; }},
      {"plane_probability[0]", [](host::MaskPlaneInput& in, float v) { in.plane_probability[0] = v; }},
      {"mask_logits[13] (query 0, voxel 13)",
       [](host::MaskPlaneInput& in, float v) { in.mask_logits[13] = v; }},
      {"embeddings[1]", [](host::MaskPlaneInput& in, float v) { in.embeddings[1] = v; }},
  };
  for (const auto& c : cases)
    for (float bad : {nan, inf}) {
      auto in = base;
      c.poison(in, bad);
      const std::string msg = error_of(in);
      EXPECT_NE(msg.find(c.field), std::string::npos) << c.field << ": '" << msg << "'";
      EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
      EXPECT_NE(msg.find("planes_from_masks"), std::string::npos) << msg;
    }
  auto in = base;
  in.offset.pop_back();
  EXPECT_NE(error_of(in).find("offset has 19 values, expected 20"), std::string::npos) << error_of(in);
  in = base;
  in.occupancy[4] = 1.5f;
  EXPECT_NE(error_of(in).find("occupancy[4] = 1.5 is not a probability"), std::string::npos);
  in = base;
  in.track_ids = {-2};
  EXPECT_NE(error_of(in).find("track_ids[0]"), std::string::npos);
  in = base;
  in.embedding_channels = 3;
  EXPECT_NE(error_of(in).find("embeddings has 2 values, expected 3"), std::string::npos) << error_of(in);
  host::PlanesFromMasksOptions o;
  o.min_voxels = 2;
  EXPECT_NE(error_of(base, o).find("min_voxels"), std::string::npos);
}

}  // namespace
}  // namespace uniplane

// The batch-norm tests' finite-difference check: the analytic reference gradients against central
// differences of the double forward, and the shader's dx against the same differences.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "engine/nn/tape.h"
#include "tests/reference/batch_norm.h"
#include "tests/reference/compare.h"
#include "tests/support/random_vectors.h"

namespace uniplane::test {

// loss(x, gamma, beta) is the double forward's scalar loss. Checks want.dx at every `stride`-th element
// (and got_dx there, unless it is null: a dx accumulated onto a base), and every dgamma and dbeta.
template <class Loss>
void expect_batch_norm_central_differences(const Loss& loss, const std::vector<double>& xd,
                                           const std::vector<double>& gd, const std::vector<double>& bd,
                                           const ref::BatchNormBackward& want,
                                           const std::vector<float>* got_dx, size_t stride) {
  const double h = 1e-5;
  for (size_t i = 0; i < xd.size(); i += std::max<size_t>(1, stride)) {
    auto p = xd, m = xd;
    p[i] += h;
    m[i] -= h;
    const double fd = (loss(p, gd, bd) - loss(m, gd, bd)) / (2 * h);
    EXPECT_NEAR(fd, want.dx[i], 1e-6 * (1 + max_abs(want.dx))) << "dx " << i;
    if (got_dx) {
      EXPECT_NEAR((*got_dx)[i], fd, 1e-5 * max_abs(want.dx) + 1e-4 * std::abs(fd)) << "dx " << i;
    }
  }
  for (size_t j = 0; j < gd.size(); ++j) {
    auto p = gd, m = gd;
    p[j] += h;
    m[j] -= h;
    EXPECT_NEAR((loss(xd, p, bd) - loss(xd, m, bd)) / (2 * h), want.dgamma[j],
                1e-6 * (1 + max_abs(want.dgamma)))
        << "dgamma " << j;
    auto pb = bd, mb = bd;
    pb[j] += h;
    mb[j] -= h;
    EXPECT_NEAR((loss(xd, gd, pb) - loss(xd, gd, mb)) / (2 * h), want.dbeta[j],
                1e-6 * (1 + max_abs(want.dbeta)))
        << "dbeta " << j;
  }
}

// The tape's gradients of x, gamma and beta (`leaves`) against central differences of the double loss
// ref_loss(x, gamma, beta) at `base` (the three inputs widened), every element.
template <class Loss>
void expect_tape_central_differences(const nn::Tape& tape, const Tensor* const (&leaves)[3],
                                     const std::vector<std::vector<double>>& base, const Loss& ref_loss) {
  for (size_t which = 0; which < 3; ++which) {
    SCOPED_TRACE(leaves[which]->name());
    const Tensor* g = tape.find_grad(*leaves[which]);
    ASSERT_NE(g, nullptr);
    std::vector<double> fd(base[which].size());
    for (size_t i = 0; i < fd.size(); ++i) {
      auto p = base, mm = base;
      p[which][i] += 1e-5;
      mm[which][i] -= 1e-5;
      fd[i] = (ref_loss(p[0], p[1], p[2]) - ref_loss(mm[0], mm[1], mm[2])) / 2e-5;
    }
    EXPECT_TRUE(ref::all_close(g->download<float>(), fd, 1e-5 * max_abs(fd), 1e-4));
  }
}

}  // namespace uniplane::test

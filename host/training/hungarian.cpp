#include "host/training/hungarian.h"

#include <cmath>
#include <limits>
#include <string>

#include "engine/util/error.h"

namespace uniplane::host::training {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The problem with nr <= nc, cost row-major nr x nc. Returns the first row that cannot be assigned at finite
// cost, or -1 on success; col4row, row4col, u, v hold the solution and its potentials.
int solve_short_rows(const std::vector<double>& cost, int nr, int nc, std::vector<int>& col4row,
                     std::vector<int>& row4col, std::vector<double>& u, std::vector<double>& v) {
  col4row.assign(nr, -1);
  row4col.assign(nc, -1);
  u.assign(nr, 0.0);
  v.assign(nc, 0.0);
  std::vector<double> shortest(nc);
  std::vector<int> path(nc);
  std::vector<char> scanned_row(nr), scanned_col(nc);

  for (int cur_row = 0; cur_row < nr; ++cur_row) {
    // Dijkstra over reduced costs from cur_row until a free column is reached.
    std::fill(shortest.begin(), shortest.end(), kInf);
    std::fill(path.begin(), path.end(), -1);
    std::fill(scanned_row.begin(), scanned_row.end(), 0);
    std::fill(scanned_col.begin(), scanned_col.end(), 0);
    double min_val = 0;
    int i = cur_row;
    int sink = -1;
    while (sink < 0) {
      scanned_row[i] = 1;
      int best = -1;
      double lowest = kInf;
      const double* row = cost.data() + size_t(i) * nc;
      for (int j = 0; j < nc; ++j) {
        if (scanned_col[j]) continue;
        const double r = min_val + row[j] - u[i] - v[j];
        if (r < shortest[j]) {
          path[j] = i;
          shortest[j] = r;
        }
        const double d = shortest[j];
        if (d < lowest || (d == lowest && best >= 0 && row4col[j] < 0 && row4col[best] >= 0)) {
          lowest = d;
          best = j;
        }
      }
      if (best < 0 || lowest == kInf) return cur_row;
      min_val = lowest;
      scanned_col[best] = 1;
      if (row4col[best] < 0) {
        sink = best;
      } else {
        i = row4col[best];
      }
    }

    // Update the potentials so that reduced costs stay >= 0 and the new path is tight.
    u[cur_row] += min_val;
    for (int r = 0; r < nr; ++r) {
      if (scanned_row[r] && r != cur_row) u[r] += min_val - shortest[col4row[r]];
    }
    for (int j = 0; j < nc; ++j) {
      if (scanned_col[j]) v[j] -= min_val - shortest[j];
    }

    // Augment along the path back to cur_row.
    int j = sink;
    while (true) {
      const int r = path[j];
      row4col[j] = r;
      std::swap(col4row[r], j);
      if (r == cur_row) break;
    }
  }
  return -1;
}

}  // namespace

Assignment solve_assignment(std::span<const double> cost, int rows, int cols) {
  if (rows < 0 || cols < 0) {
    throw Error("solve_assignment: rows and cols must be >= 0 (got " + std::to_string(rows) + " x " +
                std::to_string(cols) + ")");
  }
  if (cost.size() != size_t(rows) * size_t(cols)) {
    throw Error("solve_assignment: the cost matrix has " + std::to_string(cost.size()) + " entries, " +
                std::to_string(rows) + " x " + std::to_string(cols) + " expected");
  }
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x = cost[size_t(r) * cols + c];
      if (x == kInf) continue;
      if (!(std::abs(x) <= max_assignment_cost)) {
        const std::string what = std::isnan(x) ? "NaN" : (x == -kInf ? "-inf" : std::to_string(x));
        throw Error("solve_assignment: cost(" + std::to_string(r) + ", " + std::to_string(c) + ") is " +
                    what + "; costs must be finite with |c| <= 1e100, or +inf for a forbidden pair");
      }
    }
  }

  Assignment out;
  out.col_of_row.assign(rows, -1);
  out.row_of_col.assign(cols, -1);
  out.row_potential.assign(rows, 0.0);
  out.col_potential.assign(cols, 0.0);
  if (rows == 0 || cols == 0) return out;

  const bool transpose = rows > cols;
  const int nr = transpose ? cols : rows;
  const int nc = transpose ? rows : cols;
  std::vector<double> c(cost.begin(), cost.end());
  if (transpose) {
    for (int r = 0; r < rows; ++r) {
      for (int k = 0; k < cols; ++k) c[size_t(k) * rows + r] = cost[size_t(r) * cols + k];
    }
  }
  std::vector<int> col4row, row4col;
  std::vector<double> u, v;
  const int failed = solve_short_rows(c, nr, nc, col4row, row4col, u, v);
  if (failed >= 0) {
    const std::string side = transpose ? "column" : "row";
    const std::string other = transpose ? "row" : "column";
    const std::string with =
        failed == 0 ? "" : " together with " + side + "s 0.." + std::to_string(failed - 1);
    throw Error("solve_assignment: no feasible assignment of the " + std::to_string(rows) + " x " +
                std::to_string(cols) + " problem: " + side + " " + std::to_string(failed) +
                " cannot be assigned at finite cost" + with + " (every path to a free " + other +
                " is forbidden)");
  }
  if (transpose) {
    out.row_of_col = col4row;
    out.col_of_row = row4col;
    out.col_potential = u;
    out.row_potential = v;
  } else {
    out.col_of_row = col4row;
    out.row_of_col = row4col;
    out.row_potential = u;
    out.col_potential = v;
  }
  for (int r = 0; r < rows; ++r) {
    if (out.col_of_row[r] >= 0) out.cost += cost[size_t(r) * cols + out.col_of_row[r]];
  }
  return out;
}

}  // namespace uniplane::host::training

// Rectangular linear assignment: pick min(rows, cols) (row, column) pairs, no row or column twice, of least
// total cost. Shortest augmenting paths with dual potentials (Jonker–Volgenant as formulated by Crouse,
// "On implementing 2D rectangular assignment algorithms", IEEE TAES 2016; the algorithm scipy's
// linear_sum_assignment uses): one Dijkstra-like scan per row of the shorter side, O(short² · long).
//
// Costs are doubles, row-major (rows x cols). +inf marks a forbidden pair; NaN and -inf are refused, and so
// are finite costs of magnitude above max_assignment_cost (their potentials could overflow). When rows > cols
// the transposed problem is solved, so every column gets a row.
//
// Deterministic tie-breaking: the rows of the shorter side are inserted in increasing index order; in each
// scan, among the unscanned columns of least reduced path cost a free column (one that ends the path) is
// taken first, then the lowest column index; a column's predecessor on the path is the first scanned row
// that reached it at its final distance. The answer is a function of the matrix alone (an all-equal square
// matrix gives the identity).
#pragma once

#include <span>
#include <vector>

namespace uniplane::host::training {

// Finite costs must satisfy |c| <= this bound.
inline constexpr double max_assignment_cost = 1e100;

struct Assignment {
  std::vector<int> col_of_row;  // rows entries: the column of each row, -1 if unassigned
  std::vector<int> row_of_col;  // cols entries: the row of each column, -1 if unassigned
  double cost = 0;              // sum of cost(r, col_of_row[r]) over assigned rows
  // Dual certificate of optimality: row_potential[r] + col_potential[c] <= cost(r, c) for every finite
  // entry, with equality on assigned pairs; the potentials of the longer side are <= 0 and 0 on its
  // unassigned elements, so sum(row_potential) + sum(col_potential) == cost at the optimum.
  std::vector<double> row_potential;
  std::vector<double> col_potential;
};

// Solves the rows x cols problem (row-major cost.size() == rows * cols). Throws uniplane::Error for a bad
// shape, a NaN, -inf or too large cost (naming the entry), or when the shorter side cannot be fully assigned
// at finite cost (naming the first row, or column, that fails). rows == 0 or cols == 0 gives an empty
// assignment of cost 0.
Assignment solve_assignment(std::span<const double> cost, int rows, int cols);

}  // namespace uniplane::host::training

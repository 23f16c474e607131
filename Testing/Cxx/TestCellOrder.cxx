// CellOrder: the spread of consecutive cells tells a structured order from a shuffled one, and
// the Morton order is a permutation of the cells, the same on any number of threads, that
// keeps tied cells in their input order and brings a shuffled mesh's cells back together.
#include "CellOrder.h"
#include "TestHelpers.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

using namespace meray;
using namespace meraytest;

namespace
{

// Tetrahedra `tets` (4 ids each) in the order `order` (cell r is cell order[r]).
std::vector<std::int64_t> Permuted(
  const std::vector<std::int64_t>& tets, const std::vector<std::int64_t>& order)
{
  std::vector<std::int64_t> cells(tets.size());
  for (std::size_t r = 0; r < order.size(); ++r)
  {
    std::copy_n(tets.begin() + 4 * order[r], 4, cells.begin() + 4 * r);
  }
  return cells;
}

std::vector<std::int64_t> Shuffled(std::int64_t n, std::uint32_t seed)
{
  std::vector<std::int64_t> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), std::int64_t(0));
  std::mt19937 random(seed);
  std::shuffle(order.begin(), order.end(), random);
  return order;
}

bool IsPermutation(const std::vector<std::int64_t>& order, std::int64_t n)
{
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  for (std::int64_t c : order)
  {
    if (c < 0 || c >= n || seen[c])
    {
      return false;
    }
    seen[c] = 1;
  }
  return static_cast<std::int64_t>(order.size()) == n;
}

std::int64_t Points(const GridMesh& g)
{
  return static_cast<std::int64_t>(g.Points.size() / 3);
}

void test01_spread_tells_structured_from_shuffled()
{
  const GridMesh g = MakeGrid(12, true);
  const std::int64_t n = static_cast<std::int64_t>(g.Cells.size() / 4);
  const CellList structured{ g.Cells.data(), nullptr, 4, n };
  const double ordered = ConsecutiveCellSpread(structured, g.Points.data(), Points(g));
  // Five tetrahedra a cube, cubes row by row: consecutive centroids under an edge apart.
  MERAY_CHECK(ordered > 0.0 && ordered < 1.0);
  const std::vector<std::int64_t> cells = Permuted(g.Cells, Shuffled(n, 7));
  const CellList shuffled{ cells.data(), nullptr, 4, n };
  const double scattered = ConsecutiveCellSpread(shuffled, g.Points.data(), Points(g));
  MERAY_CHECK(scattered > ScatteredCellSpread);
  // Single-precision points measure the same cells alike (1e-6 relative: the centroids'
  // rounding).
  const std::vector<float> pointsF(g.Points.begin(), g.Points.end());
  MERAY_CHECK_CLOSE(
    ConsecutiveCellSpread(shuffled, pointsF.data(), Points(g)), scattered, 1e-6 * scattered);
  // Nothing to measure: one cell, or no sample.
  MERAY_CHECK(ConsecutiveCellSpread(
                CellList{ g.Cells.data(), nullptr, 4, 1 }, g.Points.data(), Points(g)) == 0.0);
  MERAY_CHECK(ConsecutiveCellSpread(structured, g.Points.data(), Points(g), 0) == 0.0);
}

void test02_morton_order_is_a_permutation_whatever_the_threads()
{
  const GridMesh g = MakeGrid(9, false);
  const std::int64_t n = static_cast<std::int64_t>(g.Cells.size() / 4);
  const std::vector<std::int64_t> cells = Permuted(g.Cells, Shuffled(n, 11));
  const CellList list{ cells.data(), nullptr, 4, n };
  const std::vector<std::int64_t> one = MortonCellOrder(list, g.Points.data(), Points(g), 1);
  MERAY_CHECK(IsPermutation(one, n));
  for (int threads : { 2, 3, 8 })
  {
    MERAY_CHECK(MortonCellOrder(list, g.Points.data(), Points(g), threads) == one);
  }
  // More threads than points: a thread without points leaves the bounds alone (its box used to
  // start at the origin, which moved the codes of a mesh away from it).
  const std::vector<double> far = { 10, 10, 10, 11, 10, 10, 10, 11, 10, 10, 10, 11, 11, 11, 11 };
  const std::vector<std::int64_t> two = { 0, 1, 2, 3, 1, 2, 3, 4 };
  const CellList pair{ two.data(), nullptr, 4, 2 };
  MERAY_CHECK(MortonCellOrder(pair, far.data(), 5, 8) == MortonCellOrder(pair, far.data(), 5, 1));
}

void test03_tied_cells_keep_their_input_order()
{
  // Every cell twice (c and c + n have the same centroid): c must come first, on any threads.
  const GridMesh g = MakeGrid(5, true);
  const std::int64_t n = static_cast<std::int64_t>(g.Cells.size() / 4);
  std::vector<std::int64_t> cells = g.Cells;
  cells.insert(cells.end(), g.Cells.begin(), g.Cells.end());
  const CellList list{ cells.data(), nullptr, 4, 2 * n };
  for (int threads : { 1, 2, 5 })
  {
    const std::vector<std::int64_t> order =
      MortonCellOrder(list, g.Points.data(), Points(g), threads);
    MERAY_CHECK(IsPermutation(order, 2 * n));
    std::vector<std::int64_t> rank(order.size());
    for (std::size_t r = 0; r < order.size(); ++r)
    {
      rank[order[r]] = static_cast<std::int64_t>(r);
    }
    int misplaced = 0;
    for (std::int64_t c = 0; c < n; ++c)
    {
      misplaced += rank[c] + 1 == rank[c + n] ? 0 : 1;
    }
    MERAY_CHECK(misplaced == 0);
  }
}

void test04_reordered_shuffled_cells_lie_together_again()
{
  const GridMesh g = MakeGrid(16, true);
  const std::int64_t n = static_cast<std::int64_t>(g.Cells.size() / 4);
  const std::vector<std::int64_t> cells = Permuted(g.Cells, Shuffled(n, 3));
  const CellList shuffled{ cells.data(), nullptr, 4, n };
  const std::vector<std::int64_t> order = MortonCellOrder(shuffled, g.Points.data(), Points(g), 2);
  const std::vector<std::int64_t> again = Permuted(cells, order);
  const double spread =
    ConsecutiveCellSpread(CellList{ again.data(), nullptr, 4, n }, g.Points.data(), Points(g));
  // Along the curve, about an edge apart at the median (1.30 measured; the shuffled order is
  // past 4, the structured one under 1).
  MERAY_CHECK(spread > 0.0 && spread < 1.5);
}

void test05_cells_of_any_shape_by_their_offsets()
{
  const CellMesh m = MixedBox(3, 0.2, 5);
  const std::int64_t n = m.NumberOfCells();
  const std::int64_t points = static_cast<std::int64_t>(m.Points.size() / 3);
  const CellList list{ m.Connectivity.data(), m.Offsets.data(), 0, n };
  const std::vector<std::int64_t> order = MortonCellOrder(list, m.Points.data(), points, 2);
  MERAY_CHECK(IsPermutation(order, n));
  MERAY_CHECK(ConsecutiveCellSpread(list, m.Points.data(), points) > 0.0);
}

void test06_bad_coordinates_and_ids_give_an_order_not_a_crash()
{
  GridMesh g = MakeGrid(3, true);
  const std::int64_t n = static_cast<std::int64_t>(g.Cells.size() / 4);
  // A NaN point: its cells' centroids are NaN, clamped to a code; the order is a permutation.
  g.Points[3 * 5] = std::numeric_limits<double>::quiet_NaN();
  const CellList list{ g.Cells.data(), nullptr, 4, n };
  MERAY_CHECK(IsPermutation(MortonCellOrder(list, g.Points.data(), Points(g), 2), n));
  // The spread leaves the NaN's gaps and edges out (a median of NaN would be undefined).
  MERAY_CHECK(std::isfinite(ConsecutiveCellSpread(list, g.Points.data(), Points(g))));
  // An infinite point makes the bounding cube infinite: every code 0, the input order kept.
  g.Points[3 * 5] = std::numeric_limits<double>::infinity();
  std::vector<std::int64_t> identity(static_cast<std::size_t>(n));
  std::iota(identity.begin(), identity.end(), std::int64_t(0));
  MERAY_CHECK(MortonCellOrder(list, g.Points.data(), Points(g), 2) == identity);
  // Ids outside the points (which the topology's checks refuse later) are left out of the
  // centroids; a cell of none of them is measured by none.
  g = MakeGrid(3, true);
  g.Cells[0] = -4;
  g.Cells[1] = Points(g) + 10;
  std::fill(g.Cells.begin() + 4, g.Cells.begin() + 8, Points(g));
  const CellList bad{ g.Cells.data(), nullptr, 4, n };
  MERAY_CHECK(IsPermutation(MortonCellOrder(bad, g.Points.data(), Points(g), 2), n));
  MERAY_CHECK(ConsecutiveCellSpread(bad, g.Points.data(), Points(g)) > 0.0);
}

} // namespace

int main()
{
  test01_spread_tells_structured_from_shuffled();
  test02_morton_order_is_a_permutation_whatever_the_threads();
  test03_tied_cells_keep_their_input_order();
  test04_reordered_shuffled_cells_lie_together_again();
  test05_cells_of_any_shape_by_their_offsets();
  test06_bad_coordinates_and_ids_give_an_order_not_a_crash();
  return Finish("TestCellOrder");
}

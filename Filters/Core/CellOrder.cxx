#include "CellOrder.h"

#include "Parallel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace meray
{
namespace
{

template <typename T>
bool Centroid(
  const CellList& cells, const T* xyz, std::int64_t points, std::int64_t c, double centre[3])
{
  const std::int64_t begin = cells.Offsets ? cells.Offsets[c] : cells.UniformPoints * c;
  const std::int64_t end = cells.Offsets ? cells.Offsets[c + 1] : begin + cells.UniformPoints;
  centre[0] = centre[1] = centre[2] = 0.0;
  int n = 0;
  for (std::int64_t k = begin; k < end; ++k)
  {
    const std::int64_t id = cells.Connectivity[k];
    if (id < 0 || id >= points)
    {
      continue;
    }
    for (int a = 0; a < 3; ++a)
    {
      centre[a] += static_cast<double>(xyz[3 * id + a]);
    }
    ++n;
  }
  if (n == 0)
  {
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    centre[a] /= n;
  }
  return true;
}

double Median(std::vector<double>& values)
{
  if (values.empty())
  {
    return 0.0;
  }
  auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// Bits 0, 3, 6, ... of the result are bits 0, 1, 2, ... of v (21 of them).
std::uint64_t Spread3(std::uint64_t v)
{
  v &= 0x1FFFFF;
  v = (v | (v << 32)) & 0x1F00000000FFFFULL;
  v = (v | (v << 16)) & 0x1F0000FF0000FFULL;
  v = (v | (v << 8)) & 0x100F00F00F00F00FULL;
  v = (v | (v << 4)) & 0x10C30C30C30C30C3ULL;
  v = (v | (v << 2)) & 0x1249249249249249ULL;
  return v;
}

} // namespace

template <typename T>
double ConsecutiveCellSpread(
  const CellList& cells, const T* xyz, std::int64_t points, std::int64_t samples)
{
  const std::int64_t pairs = cells.Cells - 1;
  if (pairs < 1 || samples < 1)
  {
    return 0.0;
  }
  const std::int64_t n = std::min(samples, pairs);
  std::vector<double> gaps, edges;
  gaps.reserve(n);
  edges.reserve(n);
  for (std::int64_t s = 0; s < n; ++s)
  {
    const std::int64_t c = pairs * s / n;
    double a[3], b[3];
    if (!Centroid(cells, xyz, points, c, a) || !Centroid(cells, xyz, points, c + 1, b))
    {
      continue;
    }
    // Non-finite coordinates (refused later, with the points) would break the median's order.
    const double gap = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
      (a[2] - b[2]) * (a[2] - b[2]));
    if (std::isfinite(gap))
    {
      gaps.push_back(gap);
    }
    const std::int64_t base = cells.Offsets ? cells.Offsets[c] : cells.UniformPoints * c;
    const std::int64_t p = cells.Connectivity[base], q = cells.Connectivity[base + 1];
    if (p >= 0 && p < points && q >= 0 && q < points)
    {
      double d2 = 0.0;
      for (int k = 0; k < 3; ++k)
      {
        const double d = static_cast<double>(xyz[3 * p + k]) - static_cast<double>(xyz[3 * q + k]);
        d2 += d * d;
      }
      if (std::isfinite(d2))
      {
        edges.push_back(std::sqrt(d2));
      }
    }
  }
  const double edge = Median(edges);
  return edge > 0.0 ? Median(gaps) / edge : 0.0;
}

template <typename T>
std::vector<std::int64_t> MortonCellOrder(
  const CellList& cells, const T* xyz, std::int64_t points, int threads)
{
  threads = ResolveThreadCount(threads);
  // A thread with no points leaves its box empty: the bounds do not depend on the threads.
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::vector<std::array<double, 6>> boxes(threads, { inf, inf, inf, -inf, -inf, -inf });
  ParallelForBlocks(points, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      std::array<double, 6> box = { std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity() };
      for (std::int64_t p = begin; p < end; ++p)
      {
        for (int a = 0; a < 3; ++a)
        {
          const double v = static_cast<double>(xyz[3 * p + a]);
          box[a] = std::min(box[a], v);
          box[3 + a] = std::max(box[3 + a], v);
        }
      }
      boxes[thread] = box;
    });
  double lo[3] = { std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
    std::numeric_limits<double>::infinity() };
  double extent = 0.0;
  for (int a = 0; a < 3; ++a)
  {
    double hi = -std::numeric_limits<double>::infinity();
    for (const std::array<double, 6>& box : boxes)
    {
      lo[a] = std::min(lo[a], box[a]);
      hi = std::max(hi, box[3 + a]);
    }
    extent = std::max(extent, hi - lo[a]);
  }
  // Non-finite coordinates, or none: any code will do, and 0 for all keeps the input order.
  const double scale =
    std::isfinite(extent) && extent > 0.0 ? static_cast<double>((1 << 21) - 1) / extent : 0.0;
  using Keyed = std::pair<std::uint64_t, std::int64_t>;
  std::vector<Keyed> keyed(static_cast<std::size_t>(cells.Cells));
  const std::int64_t n = cells.Cells;
  std::vector<std::int64_t> bounds(threads + 1);
  ParallelForBlocks(n, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      for (std::int64_t c = begin; c < end; ++c)
      {
        double centre[3];
        std::uint64_t code = 0;
        if (scale > 0.0 && Centroid(cells, xyz, points, c, centre))
        {
          for (int a = 0; a < 3; ++a)
          {
            // NaN (a NaN coordinate) fails both tests and goes to 0: the cast would be undefined.
            const double q = (centre[a] - lo[a]) * scale;
            const double clamped = q > 0.0 ? std::min(q, static_cast<double>((1 << 21) - 1)) : 0.0;
            code |= Spread3(static_cast<std::uint64_t>(clamped)) << a;
          }
        }
        keyed[c] = Keyed(code, c);
      }
      std::sort(keyed.begin() + begin, keyed.begin() + end);
      bounds[thread + 1] = end;
    });
  // The sorted blocks merged pairwise: (code, cell) pairs are distinct, so the order is the
  // same whatever the blocks were.
  const int blocks =
    static_cast<int>(std::max<std::int64_t>(1, std::min<std::int64_t>(threads, n)));
  bounds.resize(blocks + 1);
  for (int width = 1; width < blocks; width *= 2)
  {
    for (int b = 0; b + width < blocks; b += 2 * width)
    {
      const int last = std::min(b + 2 * width, blocks);
      std::inplace_merge(
        keyed.begin() + bounds[b], keyed.begin() + bounds[b + width], keyed.begin() + bounds[last]);
    }
  }
  std::vector<std::int64_t> order(static_cast<std::size_t>(n));
  ParallelForBlocks(n, threads,
    [&](std::int64_t begin, std::int64_t end, int)
    {
      for (std::int64_t r = begin; r < end; ++r)
      {
        order[r] = keyed[r].second;
      }
    });
  return order;
}

template double ConsecutiveCellSpread<float>(
  const CellList&, const float*, std::int64_t, std::int64_t);
template double ConsecutiveCellSpread<double>(
  const CellList&, const double*, std::int64_t, std::int64_t);
template std::vector<std::int64_t> MortonCellOrder<float>(
  const CellList&, const float*, std::int64_t, int);
template std::vector<std::int64_t> MortonCellOrder<double>(
  const CellList&, const double*, std::int64_t, int);

} // namespace meray

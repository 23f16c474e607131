#include "JoinPoints.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace meray
{

namespace
{
// Sorted indices of the points, `less` ordering them and `same` telling equal ones; then each
// run of equal points one new point, numbered by `rank` (first occurrence or sort order).
template <class Less, class Same>
JoinedPoints Join(std::int64_t n, Less less, Same same, bool inSortOrder)
{
  std::vector<std::int64_t> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), std::int64_t(0));
  std::stable_sort(order.begin(), order.end(), less); // stable: a run starts at its first
  JoinedPoints out;
  out.Map.assign(static_cast<std::size_t>(n), -1);
  std::vector<std::int64_t> runOf(static_cast<std::size_t>(n));
  std::vector<std::int64_t> firsts;
  for (std::int64_t k = 0; k < n; ++k)
  {
    if (k == 0 || !same(order[k - 1], order[k]))
    {
      firsts.push_back(order[k]);
    }
    runOf[order[k]] = static_cast<std::int64_t>(firsts.size()) - 1;
  }
  std::vector<std::int64_t> newId(firsts.size());
  if (inSortOrder)
  {
    std::iota(newId.begin(), newId.end(), std::int64_t(0));
    out.Kept = firsts;
  }
  else
  {
    std::vector<std::int64_t> runs(firsts.size());
    std::iota(runs.begin(), runs.end(), std::int64_t(0));
    std::sort(runs.begin(), runs.end(),
      [&](std::int64_t a, std::int64_t b) { return firsts[a] < firsts[b]; });
    out.Kept.resize(firsts.size());
    for (std::size_t r = 0; r < runs.size(); ++r)
    {
      newId[runs[r]] = static_cast<std::int64_t>(r);
      out.Kept[r] = firsts[runs[r]];
    }
  }
  for (std::int64_t i = 0; i < n; ++i)
  {
    out.Map[i] = newId[runOf[i]];
  }
  return out;
}

// A coordinate as a sort key: -0 as +0, NaN above everything (and never equal).
double Key(double v)
{
  return v == 0.0 ? 0.0 : v;
}
} // namespace

JoinedPoints JoinPointsByPlace(const double* xyz, std::int64_t n)
{
  auto hasNaN = [xyz](std::int64_t i)
  { return std::isnan(xyz[3 * i]) || std::isnan(xyz[3 * i + 1]) || std::isnan(xyz[3 * i + 2]); };
  auto less = [&](std::int64_t a, std::int64_t b)
  {
    const bool na = hasNaN(a), nb = hasNaN(b);
    if (na || nb)
    {
      return !na && nb ? true : (na && nb ? a < b : false);
    }
    for (int c = 0; c < 3; ++c)
    {
      const double u = Key(xyz[3 * a + c]), v = Key(xyz[3 * b + c]);
      if (u != v)
      {
        return u < v;
      }
    }
    return false;
  };
  auto same = [&](std::int64_t a, std::int64_t b)
  {
    return !hasNaN(a) && !hasNaN(b) && Key(xyz[3 * a]) == Key(xyz[3 * b]) &&
      Key(xyz[3 * a + 1]) == Key(xyz[3 * b + 1]) && Key(xyz[3 * a + 2]) == Key(xyz[3 * b + 2]);
  };
  return Join(n, less, same, false);
}

JoinedPoints JoinPointsByNumber(const std::int64_t* numbers, std::int64_t n)
{
  return Join(
    n, [numbers](std::int64_t a, std::int64_t b) { return numbers[a] < numbers[b]; },
    [numbers](std::int64_t a, std::int64_t b) { return numbers[a] == numbers[b]; }, true);
}

} // namespace meray

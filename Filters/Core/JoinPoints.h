/**
 * @file JoinPoints.h
 * @brief Points that are one point stored several times, as one: what blocks, pieces and zones
 * of a mesh file share where they meet.
 *
 * A mesh split into blocks (Exodus element blocks, CGNS zones, `.pvtu` pieces) stores each
 * block's points with it, so the points on the interfaces come twice or more, and the cells on
 * either side share no point id: the merged grid would have faces inside it that meet no
 * neighbour. Joined, it is conforming again. Points are one when their coordinates are equal
 * bit for bit (-0 and +0 alike; a NaN point is never joined), or, when the file numbers its
 * nodes (Exodus' global node ids), when their numbers are equal.
 */
#ifndef meray_JoinPoints_h
#define meray_JoinPoints_h

#include <cstdint>
#include <vector>

namespace meray
{

/// The joined points: `Map[i]` is the new id of point i, `Kept[k]` the old id whose data new
/// point k keeps (its first occurrence).
struct JoinedPoints
{
  std::vector<std::int64_t> Map;
  std::vector<std::int64_t> Kept;
};

/// Joins the `n` points at `xyz` (3 doubles each) that are at the same place; new ids follow
/// the order of first occurrence.
JoinedPoints JoinPointsByPlace(const double* xyz, std::int64_t n);

/// Joins the `n` points with equal `numbers`; new ids follow the numbers' order (the file's).
JoinedPoints JoinPointsByNumber(const std::int64_t* numbers, std::int64_t n);

} // namespace meray

#endif

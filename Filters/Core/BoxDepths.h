/**
 * @file BoxDepths.h
 * @brief Where each ray of a view lies inside an axis-aligned box of data space.
 *
 * A distributed render gives each process the cells of one box of a partition of space (with
 * the cells that straddle its faces on both sides). When every process integrates only the
 * part of each ray inside its own box, every ray segment is integrated by exactly one process,
 * and compositing the images in the boxes' depth order gives the serial picture. The depths
 * where a ray crosses a face shared by two boxes are computed by the same expression from the
 * same plane on both sides, so the two parts meet exactly.
 */
#ifndef meray_BoxDepths_h
#define meray_BoxDepths_h

#include "View.h"

#include <cstdint>

namespace meray
{

/// For every pixel of `view` (row-major, Width x Height), the depths (t units, as
/// RenderOptions::DepthStart and DepthLimit) where its ray enters and leaves the box
/// [bounds[0], bounds[1]] x [bounds[2], bounds[3]] x [bounds[4], bounds[5]] of the data space
/// of view.DataToView, half-open ([lo, hi): a ray lying in a face shared by two boxes belongs to
/// the upper one). Infinite bounds are allowed (a face pushed out of the way). A ray that
/// misses the box gets start = +inf and limit = -inf. `limit` is combined with what it holds
/// (the smaller depth is kept), so a z-buffer's limits can be passed in; false when the
/// transform cannot be inverted (nothing written).
bool ComputeBoxDepths(const View& view, const double bounds[6], double* start, double* limit);

} // namespace meray

#endif

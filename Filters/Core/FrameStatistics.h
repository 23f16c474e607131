/**
 * @file FrameStatistics.h
 * @brief What one frame did and cost, and the segments of a traced ray.
 */
#ifndef meray_FrameStatistics_h
#define meray_FrameStatistics_h

#include "ExactPredicates.h"

#include <cstddef>
#include <cstdint>

namespace meray
{

/// What one frame did and cost.
struct FrameStatistics
{
  std::uint64_t Rays = 0;       ///< pixels with at least one entry
  std::uint64_t Entries = 0;    ///< (pixel, entry face) pairs
  std::uint64_t Steps = 0;      ///< cells traversed
  std::uint64_t CellPieces = 0; ///< native interpolation: pieces integrated in non-tetrahedra
  std::uint64_t InverseMapFailures = 0; ///< native interpolation: Newton did not converge
  std::uint64_t LostRays = 0;           ///< walks that found no exit (must stay 0)
  std::uint64_t Reentries = 0;          ///< walks started after the first on the same ray
  std::uint64_t Overlaps = 0;           ///< entries met while another walk was active
  std::uint64_t FrontFaces = 0;         ///< boundary faces rays may enter this frame
  /// Pixels whose ray crosses the boundary (exact, see MissingRays.h) but was never walked
  /// (must stay 0); -1: not counted (RenderOptions::CountMissingRays off).
  std::int64_t MissingRays = -1;
  /// Empty-space skipping: cells walked and integrated (-1: skipping off or path lengths
  /// asked for, every cell is), and whether this frame recomputed them (new transfer
  /// function, scalars, points or mesh).
  std::int64_t VisibleCells = -1;
  bool RebuiltVisibility = false;
  PredicateCounters Predicates;
  bool TransformedPoints = false; ///< the view changed and the points were re-projected
  bool UpdatedFaceCache = false;  ///< ME face records were updated for a new view
  std::int64_t EyeCell = -1;      ///< perspective: the cell holding the eye, or -1
  std::size_t EntryBytes = 0;     ///< peak bytes of per-tile entry lists and face bins
  double SetupSeconds = 0.0, RaySeconds = 0.0;
  double MissingRaySeconds = 0.0; ///< the missing-ray count, after the rays
};

/// One piece of a traced ray, for tests and diagnostics.
struct RaySegment
{
  std::int64_t Cell;
  double T0, T1; ///< depth interval
  double S0, S1; ///< scalar at both ends
};

} // namespace meray

#endif

/**
 * @file FrameStatistics.h
 * @brief What one frame did and cost, and the segments of a traced ray.
 */
#ifndef meray_FrameStatistics_h
#define meray_FrameStatistics_h

#include "ExactPredicates.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace meray
{

/// Which walk ran a frame's rays.
enum class WalkPath
{
  Scalar = 0,
  AVX2 = 1,  ///< the vectorised tetrahedral walk, four rays at once (AVX2 and FMA)
  AVX512 = 2 ///< the vectorised tetrahedral walk, eight rays at once (AVX-512 F and DQ)
};

/// Why a frame that was asked for the vectorised walk ran the scalar one.
enum class ScalarWalkReason
{
  None = 0,           ///< the vectorised walk ran
  Off = 1,            ///< RenderOptions::Vectorized was false
  Unsupported = 2,    ///< not an x86-64 build, or the CPU lacks AVX2 or FMA
  NotTetrahedral = 3, ///< the mesh has other cells than tetrahedra
  CellScalars = 4,    ///< cell scalars (the vectorised walk interpolates point scalars)
  TooLarge = 5        ///< 2^30 cells or more (the lanes compute neighbour slots in 32 bits)
};

/// The vectorised walk's work in a frame: its steps, and why lanes handed their rays back to
/// the scalar walk (which goes on with them exactly where the lane stopped).
struct VectorWalkStatistics
{
  std::uint64_t Lanes = 0;      ///< times a ray's walk was loaded into a lane
  std::uint64_t Iterations = 0; ///< lane-block iterations (four or eight lane slots each)
  std::uint64_t Steps = 0;      ///< cell steps whose geometry the lanes decided
  /// Cell steps of lanes whose filtered side tests were uncertain (or whose topology was
  /// broken): taken by the exact scalar step, the lane going on after it.
  std::uint64_t ExactSteps = 0;
  /// Side values the lanes refined themselves (in the Predicates' RefinedValues too).
  std::uint64_t RefinedValues = 0;
  std::uint64_t LeftCells = 0;  ///< lane runs that left the mesh or its visible cells
  std::uint64_t Opaque = 0;     ///< ... that reached the maximum opacity
  std::uint64_t EntryAhead = 0; ///< ... that met another entry before the exit (overlaps)
  std::uint64_t DepthLimit = 0; ///< ... that reached the depth limit (z-buffer)
  std::uint64_t Budget = 0;     ///< ... that ran out of the stuck-walk budget
  std::uint64_t Lost = 0;       ///< ... whose exact step found no exit
  /// The lanes' cell steps by who integrated them and why (LaneIntegrationReason in
  /// VectorWalk.h): [0] the lanes, [1..4] the scalar code: zero length, a new piece, thick,
  /// another integrator.
  std::uint64_t Integrations[5] = { 0, 0, 0, 0, 0 };
};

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
  /// ME, tetrahedra: the bytes of cell and point records that RenderOptions::RecordMemoryLimit
  /// declined (the walk read the mesh's arrays instead); 0 when they were built.
  std::int64_t DeclinedRecordBytes = 0;
  std::int64_t EyeCell = -1;      ///< perspective: the cell holding the eye, or -1
  std::size_t EntryBytes = 0;     ///< peak bytes of per-tile entry lists and face bins
  double SetupSeconds = 0.0, RaySeconds = 0.0;
  /// Parts of the frame's preparation: projecting the points into the view (before the
  /// setup, 0 when the view did not change), and, inside SetupSeconds, the visible-cell mask
  /// with its entry faces (0 when it was still valid) and the front faces with their tile bins.
  double ViewSeconds = 0.0, VisibilitySeconds = 0.0, FrontFaceSeconds = 0.0;
  WalkPath Walk = WalkPath::Scalar;                      ///< which walk ran the rays
  ScalarWalkReason ScalarReason = ScalarWalkReason::Off; ///< why not the vectorised one
  VectorWalkStatistics Vector;
  double MissingRaySeconds = 0.0; ///< the missing-ray count, after the rays
};

/// "avx512", "avx2" or "scalar".
inline const char* WalkPathName(WalkPath path)
{
  return path == WalkPath::AVX512 ? "avx512" : path == WalkPath::AVX2 ? "avx2" : "scalar";
}

/// Why the scalar walk ran, in words ("" when it did not).
inline const char* ScalarWalkReasonName(ScalarWalkReason reason)
{
  switch (reason)
  {
    case ScalarWalkReason::Off:
      return "vectorised walk off";
    case ScalarWalkReason::Unsupported:
      return "no AVX2/FMA on this CPU or build";
    case ScalarWalkReason::NotTetrahedral:
      return "mesh not all tetrahedra";
    case ScalarWalkReason::CellScalars:
      return "cell scalars";
    case ScalarWalkReason::TooLarge:
      return "2^30 cells or more";
    default:
      return "";
  }
}

/// How a named statistic reads: Python gives counts and bytes as int, seconds as float, flags as
/// bool and texts as str.
enum class StatisticKind
{
  Count = 0,
  Seconds = 1,
  Flag = 2,
  Text = 3,
  Bytes = 4,
  Ratio = 5 // a real number of no unit
};

/// One value of a frame's record. A dotted name ("vector_hand_backs.lost") is a member of a
/// group (Python's meray.frame_statistics nests it: stats["vector_hand_backs"]["lost"]).
struct NamedStatistic
{
  const char* Name;
  StatisticKind Kind;
  double Value;             ///< flags 0 or 1; unused for texts
  const char* Text = ""; ///< texts only
};

/// The frame's statistics as named values, appended to `out`: the one table that the VTK glue
/// (which appends its own: preprocessing, memory), Python, the CLI and the benchmarks read, so
/// that a new counter is named here and nowhere else.
void ListFrameStatistics(const FrameStatistics& s, std::vector<NamedStatistic>& out);

/// One piece of a traced ray, for tests and diagnostics.
struct RaySegment
{
  std::int64_t Cell;
  double T0, T1; ///< depth interval
  double S0, S1; ///< scalar at both ends
};

} // namespace meray

#endif

/**
 * @file VectorWalk.h
 * @brief The vectorised tetrahedral walk: four rays in flight (AVX2) or eight (AVX-512), one
 * per lane, each in its own cell; what the lanes hold and what the lane kernel calls back into
 * (internal to the renderer).
 *
 * A lane runs RayWalker::RunTetra's loop for its ray: the geometry of every step (the next
 * cell's apex, its projection, the three filtered side tests, the exit face, the exit's depth
 * and scalar, the neighbour and its visibility) for the four lanes at once, with the same
 * arithmetic as the scalar step, so that each lane takes the scalar path's decisions and
 * computes its values bit for bit; and PreIntegrated's common steps (optically thin, inside
 * one transfer-function piece or crossing into the next) with IntegrateRegrouped's
 * arithmetic, also bit for bit. What is not that loop is done by the scalar code through the
 * callbacks: the other steps' integration (the scalar path's own functions, on the lane's own
 * ScalarSample and RayAccumulator), a step whose filter is uncertain (the exact step; side
 * values whose sign is certain but that need refining are refined in the lanes), the ME
 * face cache, escaped neighbours. A lane leaves at the first loop head where RunTetra would
 * return, and its ray goes on in RayWalker::Run.
 *
 * Only plain data and declarations here: the kernel's translation units are compiled for AVX2
 * and AVX-512, and any inline function they emitted could be taken by the linker for the
 * baseline code.
 */
#ifndef meray_VectorWalk_h
#define meray_VectorWalk_h

#include "Integrator.h"

#include <cstdint>

namespace meray
{
namespace detail
{

// The lanes of a block: one 256-bit register of doubles (AVX2), or one 512-bit (AVX-512).
constexpr int NarrowLanes = 4;
constexpr int WideLanes = 8;

// Why a lane stopped running its ray (the scalar walk goes on from there).
enum LaneOutcome : std::int32_t
{
  LaneRunning = 0,
  LaneLeftCells = 1,  // the next cell is outside the mesh or not visible: re-entry or end
  LaneLost = 2,       // the exact step found no exit (broken topology)
  LaneOpaque = 3,     // the ray reached the maximum opacity
  LaneBudget = 4,     // the stuck-walk budget ran out
  LaneEntryAhead = 5, // another entry lies before the exit: overlapping walks
  LaneDepthLimit = 6, // the exit lies at or beyond the ray's depth limit (z-buffer)
  LaneOutcomes = 7
};

// What the kernel reads of the frame (the Context's fields, as plain data).
struct LaneFrame
{
  const std::int64_t* Connectivity;
  // The plain arrays (3 doubles, 1 scalar a point); null where ME's point records replace them.
  const double* ViewPoints;
  const float* ScalarsF;
  const double* ScalarsD;
  const std::uint8_t* PackedNeighbors;
  std::int64_t NeighborWidth;
  int NeighborShift;
  std::int32_t NeighborEscape;
  const std::uint64_t* Visible;
  double MaxOpacity;
  bool Perspective;
  bool FaceCache; // ME: exit depths from the face cache (through ExitDepth)
  // The lanes integrate the common step themselves (PreIntegrated with its table, a piece's
  // reciprocal widths); otherwise every step calls Integrate.
  bool LaneIntegration;
  // The transfer function (for a crossing of one breakpoint in the lanes): its breakpoints,
  // their count, the reciprocal widths and piece ends (TransferFunction::PieceEnds(1) on).
  const double* Breakpoints;
  std::int64_t Breaks;
  const double* InverseWidths;
  const double* PieceValues;
  // ME in a tetrahedral mesh: per cell its 4 point ids then its 4 neighbours (-1: none), int32,
  // 32-byte aligned; read instead of Connectivity and PackedNeighbors. Null: EME.
  const std::int32_t* CellRecords;
  // ME in a tetrahedral mesh: per point its view point (x, y, z) and scalar, 4 doubles, 32-byte
  // aligned: the apex's in one load a lane instead of four gathers. Null: EME.
  const double* PointRecords;
};

// Why a lane's step was integrated by the scalar code (Integrate) rather than in the lanes.
enum LaneIntegrationReason : int
{
  IntegratedInLanes = 0,
  IntegratedZeroLength = 1, // no length along the ray: the scalar jumps (JumpToScalar)
  IntegratedNewPiece = 2,   // the scalar left its transfer-function piece, or a piece opens
  IntegratedThick = 3,      // optical depth >= ThinDepth: exp() and the table or the integral
  IntegratedOther = 4,      // the integrator is not PreIntegrated with a table
  IntegrationReasons = 5
};

template <int Lanes>
struct LaneBlock;

// The scalar code the kernel calls for one lane; `user` is LaneBlock::User.
template <int Lanes>
struct LaneCallbacks
{
  // Integrates the lane's current cell (T0 to T1, the scalar ending at S1) into its sample and
  // accumulator, as RunTetra does (the lanes' steps the kernel does not integrate itself).
  void (*Integrate)(void* user, LaneBlock<Lanes>& block, int lane);
  // The exact scalar step of the lane's cell (Cell, entry Ids/Values/P, T0, S0); writes the
  // exit into the Exit* fields and T1, S1, TMax; false: no exit (a lost walk).
  bool (*Step)(void* user, LaneBlock<Lanes>& block, int lane);
  // ME: the exit depth of (a, b, p), face `face` of the lane's cell, from the face cache.
  bool (*ExitDepth)(void* user, const LaneBlock<Lanes>& block, int lane, int face, std::int64_t a,
    std::int64_t b, std::int64_t p, double& t1);
  // A neighbour stored outside the packed neighbours.
  std::int64_t (*Escaped)(void* user, std::int64_t slot);
};

// Structure of arrays: field[lane], entry-triangle fields [corner][lane]. The state of
// RunTetra's loop head for each lane.
template <int Lanes>
struct alignas(64) LaneBlock
{
  std::int64_t Cell[Lanes], Next[Lanes], Face[Lanes];
  std::int64_t Ids[3][Lanes];
  double Values[3][Lanes];
  double PX[3][Lanes], PY[3][Lanes], PMX[3][Lanes], PMY[3][Lanes]; // RayPoints of Ids
  double PZ[3][Lanes], PS[3][Lanes]; // view depth and scalar of Ids (kept, not gathered again)
  double Sigma[Lanes];               // +1.0 or -1.0
  double T0[Lanes], S0[Lanes], T1[Lanes], S1[Lanes], TMax[Lanes];
  double TEntry[Lanes], TLimit[Lanes];
  double RayP[Lanes], RayQ[Lanes]; // parallel: Ox, Oy; perspective: U, V
  double Scale[Lanes];             // the ray's LengthScale()
  std::int64_t Budget[Lanes];
  std::int64_t Active[Lanes]; // all ones for a lane holding a ray
  std::int64_t Outcome[Lanes];
  std::uint64_t Steps[Lanes];
  // The exact step's result (Step), in TetraExit's terms.
  std::int64_t ExitApex[Lanes], ExitK[Lanes], ExitFace[Lanes];
  double ExitPX[Lanes], ExitPY[Lanes], ExitPMX[Lanes], ExitPMY[Lanes];
  double ExitSideK1[Lanes], ExitSideK[Lanes];
  // Each lane's own integration state: the scalar path's structs, whose fields a step changes
  // held apart while the lane runs (the lanes integrate on them; PackIntegration and
  // UnpackIntegration in TileRendering.h move them): Sample's S, Interval, Tau, W, HasRgb and
  // all of Acc but PieceEnds (which follows from Piece). Sample's Rgb stays in the struct
  // (only the scalar code uses it).
  ScalarSample Sample[Lanes];
  RayAccumulator Acc[Lanes];
  double SampleS[Lanes], SampleTau[Lanes], SampleW[Lanes];
  std::int64_t SampleInterval[Lanes], SampleHasRgb[Lanes];
  double Color[3][Lanes], Alpha[Lanes];
  double PieceW[Lanes], PieceSum[Lanes], PieceW0[Lanes], PieceT0[Lanes];
  std::int64_t Piece[Lanes];
  // The transfer function on the sample's piece, so that a step reads no table: its
  // breakpoints (NaN on the outer pieces: no step stays inside them in the lanes), reciprocal
  // width and attenuations at w = 0 and 1.
  double PieceLo[Lanes], PieceHi[Lanes], PieceInverseWidth[Lanes];
  double PieceTau0[Lanes], PieceTau1[Lanes];
  double Length[Lanes];
  // Counters of the lanes' work (summed into FrameStatistics by the caller).
  std::uint64_t Iterations = 0; // kernel loop iterations (Lanes lane slots each)
  std::uint64_t VectorSteps = 0;
  std::uint64_t ExactSteps = 0;    // steps whose filter was uncertain: done by Step
  std::uint64_t Evaluations = 0;   // side tests the kernel decided (PredicateCounters)
  std::uint64_t RefinedValues = 0; // of them, refined in double-double (PredicateCounters)
  // Steps the scalar code integrated, by why ([IntegratedInLanes] stays 0: the lanes' own are
  // the kernel's steps less these).
  std::uint64_t Integrations[IntegrationReasons] = {};
  LaneFrame Frame;
  LaneCallbacks<Lanes> Calls;
  void* User = nullptr;
};

// Whether this build and CPU can run the AVX2 kernel (x86-64 with AVX2 and FMA).
bool VectorWalkSupported();
// Whether they can run the AVX-512 kernel (AVX-512 F and DQ, with AVX2 and FMA).
bool WideVectorWalkSupported();

// The kernel's refined side values (RefinedSide in VectorKernel.h), for tests against the
// exact path's: edge i from a[3i] to b[3i] (view points; ids aIds[i], bIds[i]) and the ray
// p[i], q[i] (parallel: its origin, perspective: its direction), `count` edges. Only where the
// kernel of that width runs.
template <int Lanes>
void RefineSideValues(bool perspective, int count, const double* a, const double* b,
  const std::int64_t* aIds, const std::int64_t* bIds, const double* p, const double* q,
  double* values);
template <>
void RefineSideValues<NarrowLanes>(bool perspective, int count, const double* a, const double* b,
  const std::int64_t* aIds, const std::int64_t* bIds, const double* p, const double* q,
  double* values);
template <>
void RefineSideValues<WideLanes>(bool perspective, int count, const double* a, const double* b,
  const std::int64_t* aIds, const std::int64_t* bIds, const double* p, const double* q,
  double* values);

// Runs the active lanes' loops until at least one lane stops (its Outcome set, Active
// cleared); the others stop at a loop head, ready to go on. Only where VectorWalkSupported(),
// and WideVectorWalkSupported() for the eight lanes.
void RunLanes(LaneBlock<NarrowLanes>& block);
void RunLanes(LaneBlock<WideLanes>& block);

} // namespace detail
} // namespace meray

#endif

/**
 * @file Walk.h
 * @brief The state of one walk: a ray's way through one connected part of the mesh, cell by
 * cell (internal to the renderer).
 */
#ifndef meray_Walk_h
#define meray_Walk_h

#include "ExactPredicates.h"
#include "Integrator.h"

#include <cstdint>

namespace meray
{
namespace detail
{

// The current cell, the triangle the ray entered it through (ids, edge sides, crossing sign),
// the depths and scalars of its entry and exit, and the triangle and cell it leaves into.
struct Walk
{
  std::int64_t Cell;
  std::int64_t Ids[3];
  double Values[3];
  int Sigma;
  double T0, S0, T1, S1;
  double TMax; // deepest vertex of the cell: exits never go beyond it
  std::int32_t Next;
  std::int64_t NextIds[3];
  double NextValues[3];
  int NextSigma;        // crossing sign of NextIds (differs from Sigma only after non-tetrahedra)
  int ExitFace;         // local index of the exit face in Cell
  int ExitHalf;         // which triangle (part, CellShapes.h) of a polygonal exit face
  ScalarSample Sample0; // transfer function at the current position
  double R[3];          // native interpolation: parametric point at T0, if RValid
  bool RValid;
  double R1[3]; // native interpolation: estimate of the exit's parametric point
  // Tetrahedra: the ray frame coordinates of Ids (and NextIds), if PValid (NextPValid), so
  // that each step projects only the apex.
  RayPoint P[3], NextP[3];
  bool PValid, NextPValid;
};

} // namespace detail
} // namespace meray

#endif

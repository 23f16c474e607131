/**
 * @file Polyhedra.h
 * @brief Polyhedral cells (VTK_POLYHEDRON) as tetrahedra of their own vertices.
 *
 * Each face is split into the fan from its smallest point id, the rule every other cell's
 * faces follow (CellShapes.h), so a polyhedron and its neighbours, polyhedra or not, agree on
 * every shared face. The tetrahedra are the cones from one vertex over the fan triangles of the
 * faces that do not hold it: exact, with no new point, when the polyhedron is star-shaped from
 * that vertex (every convex one is, from any vertex). The vertices are tried in increasing id
 * order and the first whose cones all have the polyhedron's orientation (exact signs; flat
 * cones, from a vertex in a face's plane, count as either) is taken. A polyhedron star-shaped
 * from none of its vertices is refused, with the reason.
 */
#ifndef meray_Polyhedra_h
#define meray_Polyhedra_h

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace meray
{

/**
 * Appends the tetrahedra (4 point ids each) of the polyhedron with faces `faces` (point ids,
 * each face a cycle) to `tets`, reading point coordinates through `point(id, xyz)`. Faces may
 * come in either orientation; they must close the surface (every edge in exactly two faces).
 * Returns false with `why` set for a surface that is open, non-manifold, of zero volume or
 * star-shaped from none of its vertices.
 */
bool DecomposePolyhedron(const std::vector<std::vector<std::int64_t>>& faces,
  const std::function<void(std::int64_t, double*)>& point, std::vector<std::int64_t>& tets,
  std::string& why);

} // namespace meray

#endif

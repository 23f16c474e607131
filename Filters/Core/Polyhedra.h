/**
 * @file Polyhedra.h
 * @brief Polyhedral cells (VTK_POLYHEDRON) as tetrahedra of their own vertices.
 *
 * Each face is split into the fan from its smallest point id, the rule every other cell's
 * faces follow (CellShapes.h), so a polyhedron and its neighbours, polyhedra or not, agree on
 * every shared face; a non-convex face, which only polyhedra have and the fan would not cover
 * once, is split by ears clipped in a canonical order instead. The tetrahedra are the cones
 * from one vertex over the triangles of the faces that do not hold it: exact, with no new point, when the polyhedron is star-shaped from
 * that vertex (every convex one is, from any vertex). The vertices are tried in increasing id
 * order and the first whose cones all have the polyhedron's orientation (exact signs; flat
 * cones, from a vertex in a face's plane, count as either) is taken. A polyhedron star-shaped
 * from none of its vertices (a cell with warped faces, as some of OpenFOAM's polyDualMesh
 * cells are) is coned from its centre instead, the mean of its vertices, as VTK's own readers
 * decompose polyhedra: a new point, with the mean of the vertices' values. A polyhedron
 * star-shaped from neither is refused, with the reason.
 */
#ifndef meray_Polyhedra_h
#define meray_Polyhedra_h

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace meray
{

/// The id DecomposePolyhedron gives the polyhedron's centre where it cones from there.
constexpr std::int64_t PolyhedronCentre = -1;

/// The mean of `n` values `value(ids[k])`, in the order DecomposePolyhedron sums its centre's
/// coordinates: the renderer's centre point is then the point whose cones were tested.
double PolyhedronMean(
  const std::int64_t* ids, std::size_t n, const std::function<double(std::int64_t)>& value);

/**
 * Appends the tetrahedra (4 point ids each) of the polyhedron with faces `faces` (point ids,
 * each face a cycle) to `tets`, reading point coordinates through `point(id, xyz)`. Faces may
 * come in either orientation; they must close the surface (every edge in exactly two faces).
 * Where the cones come from the centre, their apex is PolyhedronCentre and `centre` holds the
 * polyhedron's distinct vertices, whose mean the centre is (empty otherwise). Returns false
 * with `why` set for a surface that is open, non-manifold, of zero volume or star-shaped from
 * neither a vertex nor the centre.
 */
bool DecomposePolyhedron(const std::vector<std::vector<std::int64_t>>& faces,
  const std::function<void(std::int64_t, double*)>& point, std::vector<std::int64_t>& tets,
  std::vector<std::int64_t>& centre, std::string& why);

} // namespace meray

#endif

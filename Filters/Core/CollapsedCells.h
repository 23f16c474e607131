/**
 * @file CollapsedCells.h
 * @brief Cells with repeated point ids, as FEA meshes and VTK's own filters write them: the
 * cell each one is.
 *
 * Exporters store wedges and pyramids as hexahedra with repeated corners, tetrahedra as
 * collapsed wedges, and vtkDataSetTriangleFilter leaves tetrahedra with a repeated point
 * (zero volume) where it splits prisms. A cell's faces are merged where its ids repeat (a
 * quadrilateral with two equal corners becomes a triangle, one with fewer than three distinct
 * corners, or folded onto itself, has no area and goes), faces that cancel in pairs (the same
 * corners: nothing between them) go too, and what is left is matched against the linear cells
 * by its faces: one quadrilateral and four triangles around an apex make a pyramid, two
 * disjoint triangles joined by three quadrilaterals a wedge (two quadrilaterals or pentagons
 * joined by four or five a hexahedron or a pentagonal prism), four triangles a tetrahedron. The
 * result depends on the ids alone, so a collapsed cell and its neighbours agree on every face.
 */
#ifndef meray_CollapsedCells_h
#define meray_CollapsedCells_h

#include <cstdint>

namespace meray
{

/// CollapseCell's answer for a cell with no volume (fewer than four distinct corners, or faces
/// that all cancel): nothing to render.
constexpr int CollapsedFlat = -1;

/**
 * What a cell of `shape` (a CellShape) with corners `in` is: the shape it collapses to, with
 * its corners in that shape's VTK order in `out` (`in` unchanged when no id repeats);
 * CollapsedFlat; or 0 when the repeated ids make a polyhedron that is none of the linear cells.
 */
int CollapseCell(int shape, const std::int64_t* in, std::int64_t out[12]); // 12: MaxCellPoints

/// Whether some corner id of the cell repeats (the cheap test before CollapseCell).
bool HasRepeatedPoints(const std::int64_t* ids, int n);

} // namespace meray

#endif

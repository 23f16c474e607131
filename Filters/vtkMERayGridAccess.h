/**
 * @file    vtkMERayGridAccess.h
 * @brief   A grid's cell types, connectivity and offsets as every VTK from 9.1 on stores them.
 *
 * VTK 9.6 changed how a vtkUnstructuredGrid keeps its cells: the cell types are any
 * vtkDataArray (a constant array when every cell has one type: GetCellTypesArray() is
 * deprecated and may return null), and a vtkCellArray may store its offsets implicitly (cells
 * of one size) or in other arrays than the 32- and 64-bit AOS ones, whose getters are renamed.
 * These functions answer the same question on 9.1 (Debian), 9.2 (ParaView 5.11) and the wheels'
 * 9.5 to 9.7, and return null where the storage is not the one asked for (the caller then reads
 * through vtkCellArray's generic interface, or copies).
 *
 * Plain inline functions, not wrapped: the VTK glue's helpers.
 */
#ifndef vtkMERayGridAccess_h
#define vtkMERayGridAccess_h

#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkTypeInt32Array.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkVersionMacros.h"
#if __has_include("vtkCellTypeUtilities.h")
#include "vtkCellTypeUtilities.h"
#else
#include "vtkCellTypes.h"
#endif

#include <cstdint>
#include <vector>

#define MERAY_VTK_AT_LEAST(major, minor) (VTK_VERSION_NUMBER >= VTK_VERSION_CHECK(major, minor, 0))

namespace vtkMERayGridAccess
{
/// The grid's array of cell types (any vtkDataArray from VTK 9.6), or null.
inline vtkDataArray* CellTypes(vtkUnstructuredGrid* grid)
{
#if MERAY_VTK_AT_LEAST(9, 6)
  return grid->GetCellTypes();
#else
  return grid->GetCellTypesArray();
#endif
}

/// The grid's cell types as bytes: the array's own memory where it is a vtkUnsignedCharArray,
/// else a copy in `scratch`; null when the grid has no types.
inline const std::uint8_t* CellTypeCodes(vtkUnstructuredGrid* grid, std::vector<std::uint8_t>& scratch)
{
  vtkDataArray* types = CellTypes(grid);
  if (!types)
  {
    return nullptr;
  }
  if (auto* bytes = vtkUnsignedCharArray::FastDownCast(types))
  {
    return bytes->GetPointer(0);
  }
  const vtkIdType n = types->GetNumberOfTuples();
  scratch.resize(static_cast<std::size_t>(n));
  for (vtkIdType i = 0; i < n; ++i)
  {
    scratch[i] = static_cast<std::uint8_t>(types->GetComponent(i, 0));
  }
  return scratch.data();
}

/// The first value of a VTK id array, or null for no array.
template <typename Array>
auto Values(Array* array) -> decltype(array->GetPointer(0))
{
  return array ? array->GetPointer(0) : nullptr;
}

/// The 64-bit connectivity and offsets arrays in memory, or null when stored otherwise; and
/// the 32-bit ones. VTK 9.6 names them by their layout (AOS) and gives null for another one.
#if MERAY_VTK_AT_LEAST(9, 6)
inline const vtkTypeInt64* Connectivity64(vtkCellArray* c)
{
  return Values(c->GetConnectivityAOSArray64());
}
inline const vtkTypeInt64* Offsets64(vtkCellArray* c)
{
  return Values(c->GetOffsetsAOSArray64());
}
inline const vtkTypeInt32* Connectivity32(vtkCellArray* c)
{
  return Values(c->GetConnectivityAOSArray32());
}
inline const vtkTypeInt32* Offsets32(vtkCellArray* c)
{
  return Values(c->GetOffsetsAOSArray32());
}
#else
inline const vtkTypeInt64* Connectivity64(vtkCellArray* c)
{
  return c->IsStorage64Bit() ? Values(c->GetConnectivityArray64()) : nullptr;
}
inline const vtkTypeInt64* Offsets64(vtkCellArray* c)
{
  return c->IsStorage64Bit() ? Values(c->GetOffsetsArray64()) : nullptr;
}
inline const vtkTypeInt32* Connectivity32(vtkCellArray* c)
{
  return c->IsStorage64Bit() ? nullptr : Values(c->GetConnectivityArray32());
}
inline const vtkTypeInt32* Offsets32(vtkCellArray* c)
{
  return c->IsStorage64Bit() ? nullptr : Values(c->GetOffsetsArray32());
}
#endif

/// VTK's class name of a cell type ("vtkQuadraticTetra"), or null for an unknown id.
inline const char* CellClassName(int type)
{
#if __has_include("vtkCellTypeUtilities.h")
  return vtkCellTypeUtilities::GetClassNameFromTypeId(type);
#else
  return vtkCellTypes::GetClassNameFromTypeId(type);
#endif
}
} // namespace vtkMERayGridAccess

#endif

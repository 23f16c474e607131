/**
 * @class   vtkMERayOFFWriter
 * @brief   Writes a grid of tetrahedra, hexahedra and voxels as the OFF-like volume file of
 *          Pina's thesis and ZSweep (read back by vtkMERayOFFReader).
 *
 * The input is any vtkDataSet whose cells are all tetrahedra, hexahedra or voxels (a
 * vtkUnstructuredGrid, a vtkStructuredGrid, a vtkImageData); voxels are written as hexahedra
 * (their vertices reordered), the only 8-vertex cell the format has. Any other cell (a wedge,
 * a pyramid, a triangle, a quadratic cell) is refused with an error naming the cell and its
 * type, and nothing is written: the format cannot hold it, and splitting cells behind the
 * user's back would change the grid. Tetrahedralise such a grid first (vtkDataSetTriangleFilter).
 *
 * The vertex columns are every one-component point-data array, the active scalars first, the
 * others in their order; arrays of more components are left out with a warning, and so is
 * cell data (the format stores point scalars only). A grid with no such point array is refused:
 * the format needs at least one scalar per vertex (convert cell scalars with
 * vtkCellDataToPointData first). Numbers are written in the shortest text that reads back as
 * the same double, so a write and a read give the same grid, point for point.
 *
 * On an error the writer calls vtkErrorMacro with one line, keeps it in GetLastErrorMessage(),
 * sets the error code and Write() returns 0; no file is written (a failure while writing
 * removes the incomplete file).
 *
 * @sa vtkMERayOFFReader
 */
#ifndef vtkMERayOFFWriter_h
#define vtkMERayOFFWriter_h

#include "merayFiltersModule.h" // for export macro
#include "vtkVersionMacros.h" // for VTK_VERSION_NUMBER
#include "vtkWriter.h"

#include <string> // for std::string

class vtkDataSet;

class MERAYFILTERS_EXPORT vtkMERayOFFWriter : public vtkWriter
{
public:
  static vtkMERayOFFWriter* New();
  vtkTypeMacro(vtkMERayOFFWriter, vtkWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The file to write (no default).
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /// Whether the file starts with a `# scalars: NAME ...` comment naming the point arrays, so
  /// vtkMERayOFFReader restores the names (default on). ZSweep and the thesis' tools skip the
  /// comment; turn it off for readers that take no comments at all (HAVS).
  vtkSetMacro(WriteArrayNames, bool);
  vtkGetMacro(WriteArrayNames, bool);
  vtkBooleanMacro(WriteArrayNames, bool);
  ///@}

  /// The input (a vtkDataSet).
  vtkDataSet* GetInput();

  /// The error of the last Write(), one line, or "" if it succeeded.
  const char* GetLastErrorMessage() const { return this->LastErrorMessage.c_str(); }

protected:
  vtkMERayOFFWriter();
  ~vtkMERayOFFWriter() override;

  // VTK 9.7's vtkWriter calls WriteDataAndReturn(), earlier ones WriteData().
#if VTK_VERSION_NUMBER >= VTK_VERSION_CHECK(9, 7, 0)
  bool WriteDataAndReturn() override;
#else
  void WriteData() override;
#endif
  int FillInputPortInformation(int port, vtkInformation* info) override;

  char* FileName = nullptr;
  bool WriteArrayNames = true;

private:
  vtkMERayOFFWriter(const vtkMERayOFFWriter&) = delete;
  // Writes the file; false (error set) when it cannot.
  bool WriteFile();
  void operator=(const vtkMERayOFFWriter&) = delete;

  void Fail(unsigned long code, const std::string& message);

  std::string LastErrorMessage;
};

#endif

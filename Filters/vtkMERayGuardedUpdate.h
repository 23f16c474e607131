/**
 * @class   vtkMERayGuardedUpdate
 * @brief   Updates a VTK algorithm so that an exception from it is an error, not the end.
 *
 * VTK's readers trust the sizes a file declares: a damaged `.vtu` (a block size taken from
 * garbage in its appended data) makes vtkXMLUnstructuredGridReader allocate what it says, and
 * the std::bad_alloc that follows escapes VTK into Python's wrapper, which cannot catch it:
 * the process aborts. Update() runs the algorithm's Update() inside a C++ try block and returns
 * 0 with GetLastError() set instead. The algorithm's output is then unusable (discard it).
 * meray.data.read_grid reads every file through it.
 *
 * @sa vtkMERayVolumeMapper
 */
#ifndef vtkMERayGuardedUpdate_h
#define vtkMERayGuardedUpdate_h

#include "merayFiltersModule.h" // for export macro
#include "vtkObject.h"

#include <string> // for std::string

class vtkAlgorithm;

class MERAYFILTERS_EXPORT vtkMERayGuardedUpdate : public vtkObject
{
public:
  static vtkMERayGuardedUpdate* New();
  vtkTypeMacro(vtkMERayGuardedUpdate, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Calls algorithm->Update(); 0, with GetLastError() saying why, if it threw.
  int Update(vtkAlgorithm* algorithm);

  /// Why the last Update() failed ("" after one that did not).
  const char* GetLastError();

protected:
  vtkMERayGuardedUpdate() = default;
  ~vtkMERayGuardedUpdate() override = default;

private:
  vtkMERayGuardedUpdate(const vtkMERayGuardedUpdate&) = delete;
  void operator=(const vtkMERayGuardedUpdate&) = delete;

  std::string LastError;
};

#endif

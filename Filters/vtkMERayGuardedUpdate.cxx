#include "vtkMERayGuardedUpdate.h"

#include "vtkAlgorithm.h"
#include "vtkObjectFactory.h"

#include <exception>
#include <new>

vtkStandardNewMacro(vtkMERayGuardedUpdate);

//------------------------------------------------------------------------------
int vtkMERayGuardedUpdate::Update(vtkAlgorithm* algorithm)
{
  this->LastError.clear();
  if (!algorithm)
  {
    this->LastError = "no algorithm to update";
    return 0;
  }
  try
  {
    algorithm->Update();
    return 1;
  }
  catch (const std::bad_alloc&)
  {
    this->LastError = std::string(algorithm->GetClassName()) +
      " ran out of memory on the sizes it was given (those a file declares)";
  }
  catch (const std::exception& e)
  {
    this->LastError = std::string(algorithm->GetClassName()) + " failed: " + e.what();
  }
  return 0;
}

//------------------------------------------------------------------------------
const char* vtkMERayGuardedUpdate::GetLastError()
{
  return this->LastError.c_str();
}

//------------------------------------------------------------------------------
void vtkMERayGuardedUpdate::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "LastError: " << this->LastError << "\n";
}

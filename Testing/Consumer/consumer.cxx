// Downstream-user smoke test: create the mapper through meray's installed/exported interface.
#include "vtkMERayVolumeMapper.h"

#include <vtkNew.h>

#include <iostream>

int main()
{
  vtkNew<vtkMERayVolumeMapper> mapper;
  std::cout << mapper->GetClassName() << std::endl;
  return mapper->IsA("vtkUnstructuredGridVolumeMapper") ? 0 : 1;
}

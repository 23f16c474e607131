vtk_module_add_module(meray::ParaView
  CLASSES
    vtkMERayUnstructuredGridVolumeRepresentation
    vtkPVMERayVolumeMapper
    vtkSIMERayVolumeRepresentationProxy
  PRIVATE_CLASSES
    vtkMERayRankRegion)

# The MERay plugin: the meray VTK module (the same Filters/ sources and vtk.module as the VTK
# 9.1 build) and the ParaView glue, compiled against ParaView's VTK, plus the proxy XML. The
# glue's module file is not named vtk.module, so that a VTK 9.1 build collecting the tree's
# vtk.module files (vtk_module_find_modules) cannot pick it up.
paraview_add_plugin(MERay
  VERSION      "${PROJECT_VERSION}"
  MODULES      meray::Filters meray::ParaView
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/../../Filters/vtk.module"
               "${CMAKE_CURRENT_SOURCE_DIR}/Glue/merayParaView.module"
  # libmerayFilters-pv5.11.so, as ParaView names its own VTK: the VTK 9.1 build's
  # libmerayFilters.so on LD_LIBRARY_PATH (which beats the plugin's RUNPATH) would otherwise be
  # loaded in place of the plugin's, and crash ParaView.
  MODULE_ARGS  LIBRARY_NAME_SUFFIX "pv${ParaView_VERSION_MAJOR}.${ParaView_VERSION_MINOR}"
  SERVER_MANAGER_XML MERay.xml
  # The help pages need Qt Help (a Qt development package); the documentation strings stay in
  # the XML, where the GUI and Python read them.
  XML_DOCUMENTATION OFF)

"""meray: ray-casting volume rendering of unstructured grids for VTK.

The compiled classes live in the extension module ``meray.merayFilters``;
everything it exports is re-exported here, e.g. ``meray.vtkMERayVolumeMapper``.
"""

# Import the VTK Python modules meray's classes derive from or return, so that
# their wrapped types are registered before ours.
import vtkmodules.vtkCommonCore  # noqa: F401
import vtkmodules.vtkCommonDataModel  # noqa: F401
import vtkmodules.vtkCommonExecutionModel  # noqa: F401
import vtkmodules.vtkRenderingCore  # noqa: F401
import vtkmodules.vtkRenderingVolume  # noqa: F401

# These two register the OpenGL2 object-factory overrides (render window,
# vtkOpenGLRayCastImageDisplayHelper, ...). Without them the abstract
# vtkRayCastImageDisplayHelper has no implementation and the mapper crashes.
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401
import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401

from .merayFilters import *  # noqa: F401,F403

__version__ = "0.1.0"

from .render import (  # noqa: E402,F401
    MERayError,
    composite_over,
    default_property,
    fit_camera,
    grid_ray_view,
    make_volume,
    ray_view,
    render_array,
    transfer_property,
    write_image,
    write_png,
    write_ppm,
)
from .statistics import frame_statistics  # noqa: E402,F401
from . import data  # noqa: E402,F401

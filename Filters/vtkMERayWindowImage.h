/**
 * @class   vtkMERayWindowImage
 * @brief   Blends the mapper's finished float image onto the render window's framebuffer.
 *
 * The image (premultiplied RGBA floats, one per viewport pixel, rows from the bottom) is
 * uploaded as a 32-bit float texture and drawn on a viewport-sized quad whose fragment shader
 * fetches the texel of its own pixel (`texelFetch` at `gl_FragCoord`): no texture coordinates,
 * no filter, no stretch. The premultiplied blend (colour + under x (1 - alpha)) is computed in
 * the shader over a copy of the framebuffer under the viewport, so the window holds the float
 * blend rounded once (GL's own blending into 8-bit buffers would round the image to bytes
 * first); where the framebuffer cannot be copied (multisampled, or read and draw framebuffers
 * differ) GL blends (`GL_ONE, GL_ONE_MINUS_SRC_ALPHA`). With a depth in [0, 1] the quad is
 * depth-tested there without writing depth (opaque geometry in front hides the volume). The
 * blend and depth settings it changes are restored through the window's vtkOpenGLState; like
 * VTK's own passes it leaves its program bound. Viewports wider or
 * taller than the largest texture are drawn in tiles.
 *
 * Capture() must be called before the rays are cast: a ProgressEvent observer may run a GUI's
 * event loop (ParaView's Qt client does), whose widgets then make their own GL context
 * current, bind their own framebuffer or repaint the view's widget (a state reset and a blit
 * into the widget's framebuffer). Capture() pushes the GL state VTK tracks; Draw() (or
 * Restore(), when a render ends without drawing) makes the window's context current again and
 * pops it, in GL and in VTK's state cache alike, so the picture and the rest of VTK's frame go
 * where they went before the rays. VTK 9.1's vtkOpenGLRayCastImageDisplayHelper did neither, which left ParaView's GUI
 * view empty ("Invalid operation") with ME-Ray and with VTK's own Bunyk mapper.
 *
 * A plain C++ class, not wrapped: vtkMERayVolumeMapper's private helper.
 *
 * @sa vtkMERayVolumeMapper
 */
#ifndef vtkMERayWindowImage_h
#define vtkMERayWindowImage_h

#include <memory>
#include <string>

class vtkOpenGLRenderWindow;
class vtkRenderer;
class vtkWindow;

class vtkMERayWindowImage
{
public:
  vtkMERayWindowImage();
  ~vtkMERayWindowImage();
  vtkMERayWindowImage(const vtkMERayWindowImage&) = delete;
  vtkMERayWindowImage& operator=(const vtkMERayWindowImage&) = delete;

  /// Saves the GL state of `ren`'s window as VTK tracks it (vtkOpenGLState::Push; its context
  /// is current): framebuffers, viewport, scissor, blending, depth, program, textures.
  void Capture(vtkRenderer* ren);

  /// Makes the captured window's context current again and sets its GL state back to what
  /// Capture() saved (vtkOpenGLState::Pop); nothing when there is nothing captured. Draw()
  /// calls it first; a render that ends without drawing must call it too.
  void Restore();

  /// Blends `rgba` (`width` x `height`, the renderer's viewport in pixels) over the window's
  /// framebuffer; `depth` in [0, 1] is the window depth to test at, below 0 none. False, with
  /// the reason in `error`, when the window has no OpenGL context or the shader fails.
  bool Draw(vtkRenderer* ren, const float* rgba, int width, int height, float depth,
    std::string& error);

  void ReleaseGraphicsResources(vtkWindow* win);

private:
  // Copies the framebuffer under the viewport into a texture, for the blend in the shader;
  // false where it cannot be copied (the blend is then GL's).
  bool CopyUnder(vtkOpenGLRenderWindow* window, const int viewport[4]);

  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif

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
 * depth-tested there without writing depth (opaque geometry in front hides the volume). Every
 * GL setting it changes is restored through the window's vtkOpenGLState. Viewports wider or
 * taller than the largest texture are drawn in tiles.
 *
 * Capture() must be called before the rays are cast: a ProgressEvent observer may run a GUI's
 * event loop (ParaView's Qt client does), whose widgets then make their own GL context
 * current, bind their own framebuffer or repaint the view's widget (a blit through VTK's state
 * into the widget's framebuffer). Draw() makes the window's context current again and sets the
 * framebuffers, viewport and scissor back to what Capture() saw, in GL and in VTK's state cache
 * alike, so the picture goes where the rest of VTK's frame goes. VTK 9.1's vtkOpenGLRayCastImageDisplayHelper did neither, which left ParaView's GUI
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

  /// Records the framebuffers `ren`'s window draws into now (its context is current).
  void Capture(vtkRenderer* ren);

  /// Blends `rgba` (`width` x `height`, the renderer's viewport in pixels) over the window's
  /// framebuffer; `depth` in [0, 1] is the window depth to test at, below 0 none. False, with
  /// the reason in `error`, when the window has no OpenGL context or the shader fails.
  bool Draw(vtkRenderer* ren, const float* rgba, int width, int height, float depth,
    std::string& error);

  void ReleaseGraphicsResources(vtkWindow* win);

private:
  // Sets the framebuffers, viewport and scissor back to what Capture() saw.
  void Restore(vtkOpenGLRenderWindow* window);
  // Copies the framebuffer under the viewport into a texture, for the blend in the shader;
  // false where it cannot be copied (the blend is then GL's).
  bool CopyUnder(vtkOpenGLRenderWindow* window, const int viewport[4]);

  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif

#include "vtkMERayWindowImage.h"

#include "vtkNew.h"
#include "vtkOpenGLQuadHelper.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLShaderCache.h"
#include "vtkOpenGLState.h"
#include "vtkRenderer.h"
#include "vtkShaderProgram.h"
#include "vtkTextureObject.h"
#include "vtkWeakPointer.h"
#if __has_include("vtk_glad.h") // VTK >= 9.4 loads OpenGL with glad, before with GLEW
#include "vtk_glad.h"
#else
#include "vtk_glew.h"
#endif

#include <algorithm>
#include <cstddef>
#include <vector>

namespace
{
// The quad covers the viewport; each fragment fetches the texel of its own pixel, so the image
// reaches the framebuffer 1:1 whatever the quad's texture coordinates would interpolate to.
// With `under` (a copy of the framebuffer under the viewport) the premultiplied blend is done
// here in float and the framebuffer rounds once; GL's blending into an 8-bit framebuffer (the
// fallback) quantises the source to bytes first, off the float blend (docs/paraview.md).
// texCoord is read only to keep the quad helper's texCoordIn attribute alive (it binds it).
const char* const FragmentShader = R"(//VTK::System::Dec
in vec2 texCoord;
uniform sampler2D image;
uniform sampler2D under;
uniform int blendHere;
uniform vec2 viewportOrigin;
uniform vec2 imageScale;
uniform ivec2 tileOrigin;
uniform ivec2 tileSize;
uniform float depth;
//VTK::Output::Dec
void main()
{
  ivec2 fragment = ivec2(floor(gl_FragCoord.xy - viewportOrigin));
  ivec2 pixel = ivec2(floor((gl_FragCoord.xy - viewportOrigin) * imageScale)) - tileOrigin;
  if (any(lessThan(pixel, ivec2(0))) || any(greaterThanEqual(pixel, tileSize)) ||
    texCoord.x < -1.0)
  {
    discard;
  }
  vec4 source = texelFetch(image, pixel, 0);
  if (blendHere != 0)
  {
    source += texelFetch(under, fragment, 0) * (1.0 - source.a);
  }
  gl_FragData[0] = source;
  gl_FragDepth = depth;
}
)";
}

struct vtkMERayWindowImage::Internals
{
  vtkNew<vtkTextureObject> Texture;
  vtkNew<vtkTextureObject> Under; // the framebuffer's pixels under the viewport
  std::unique_ptr<vtkOpenGLQuadHelper> Quad;
  vtkWeakPointer<vtkOpenGLRenderWindow> QuadWindow; // the window Quad was built in

  // The window whose GL state Capture() pushed (vtkOpenGLState::Push), until Restore() pops it.
  vtkWeakPointer<vtkOpenGLRenderWindow> CapturedWindow;
  bool Pushed = false;

  std::vector<float> Tile; // a tile's texels when the viewport exceeds the largest texture
};

//------------------------------------------------------------------------------
vtkMERayWindowImage::vtkMERayWindowImage()
  : Internal(new Internals)
{
  this->Internal->Texture->SetMinificationFilter(vtkTextureObject::Nearest);
  this->Internal->Texture->SetMagnificationFilter(vtkTextureObject::Nearest);
  this->Internal->Texture->SetWrapS(vtkTextureObject::ClampToEdge);
  this->Internal->Texture->SetWrapT(vtkTextureObject::ClampToEdge);
}

//------------------------------------------------------------------------------
vtkMERayWindowImage::~vtkMERayWindowImage() = default;

//------------------------------------------------------------------------------
void vtkMERayWindowImage::Capture(vtkRenderer* ren)
{
  Internals& in = *this->Internal;
  this->Restore(); // a Capture() never restored (cannot happen with the mapper's guard)
  in.CapturedWindow = vtkOpenGLRenderWindow::SafeDownCast(ren->GetRenderWindow());
  if (in.CapturedWindow)
  {
    in.CapturedWindow->GetState()->Push();
    in.Pushed = true;
  }
}

//------------------------------------------------------------------------------
void vtkMERayWindowImage::Restore()
{
  Internals& in = *this->Internal;
  if (!in.Pushed)
  {
    return;
  }
  in.Pushed = false;
  vtkOpenGLRenderWindow* window = in.CapturedWindow;
  if (!window)
  {
    return; // the window went away with its context and state
  }
  // What may have happened under the rays: Qt made its own context current, bound its widget's
  // framebuffer behind VTK's state cache, or repainted the widget (a state Reset and a blit).
  // Pop sets GL and the cache back to what Capture() pushed, framebuffers included.
  if (!window->IsCurrent())
  {
    window->MakeCurrent();
  }
  window->GetState()->Pop();
}

//------------------------------------------------------------------------------
bool vtkMERayWindowImage::Draw(
  vtkRenderer* ren, const float* rgba, int width, int height, float depth, std::string& error)
{
  Internals& in = *this->Internal;
  auto* window = vtkOpenGLRenderWindow::SafeDownCast(ren->GetRenderWindow());
  if (!window)
  {
    error = "the render window is not an OpenGL render window: nothing drawn";
    return false;
  }
  // A quad built in another window that still exists is released in that window's context,
  // before this one's state is restored (making a Qt window current rebinds its framebuffer).
  if (in.Quad && in.QuadWindow && in.QuadWindow != window)
  {
    vtkOpenGLRenderWindow* old = in.QuadWindow;
    old->MakeCurrent();
    this->ReleaseGraphicsResources(old);
  }
  if (in.Quad && (!in.QuadWindow || !in.Quad->Program))
  {
    in.Quad.reset(); // its window and context are gone, and its GL objects with them
  }
  // The rays' progress observers may have run another context's drawing (see the class doc).
  if (in.CapturedWindow == window)
  {
    this->Restore();
  }
  else if (!window->IsCurrent())
  {
    window->MakeCurrent();
  }

  if (!in.Quad)
  {
    in.Quad.reset(new vtkOpenGLQuadHelper(window, nullptr, FragmentShader, ""));
    in.QuadWindow = window;
  }
  else
  {
    window->GetShaderCache()->ReadyShaderProgram(in.Quad->Program);
  }
  vtkShaderProgram* program = in.Quad->Program;
  if (!program || !program->GetCompiled())
  {
    error = "the shader that draws the image onto the window did not compile";
    return false;
  }

  vtkOpenGLState* state = window->GetState();
  vtkOpenGLState::ScopedglEnableDisable blendSaver(state, GL_BLEND);
  vtkOpenGLState::ScopedglEnableDisable depthTestSaver(state, GL_DEPTH_TEST);
  vtkOpenGLState::ScopedglBlendFuncSeparate blendFuncSaver(state);
  vtkOpenGLState::ScopedglDepthMask depthMaskSaver(state);
  int viewport[4];
  state->vtkglGetIntegerv(GL_VIEWPORT, viewport);
  const bool blendHere = this->CopyUnder(window, viewport);
  if (blendHere)
  {
    state->vtkglDisable(GL_BLEND);
  }
  else
  {
    state->vtkglEnable(GL_BLEND);
    state->vtkglBlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  }
  state->vtkglDepthMask(GL_FALSE);
  if (depth >= 0.0f && depth <= 1.0f)
  {
    state->vtkglEnable(GL_DEPTH_TEST);
  }
  else
  {
    state->vtkglDisable(GL_DEPTH_TEST);
  }

  const float viewportOrigin[2] = { static_cast<float>(viewport[0]),
    static_cast<float>(viewport[1]) };
  // 1 when the viewport is the image's size, as VTK sets it for the renderer.
  const float imageScale[2] = { viewport[2] > 0 ? static_cast<float>(width) / viewport[2] : 1.0f,
    viewport[3] > 0 ? static_cast<float>(height) / viewport[3] : 1.0f };
  program->SetUniform2f("viewportOrigin", viewportOrigin);
  program->SetUniform2f("imageScale", imageScale);
  program->SetUniformf("depth", std::max(0.0f, std::min(1.0f, depth)));
  program->SetUniformi("blendHere", blendHere ? 1 : 0);
  if (blendHere)
  {
    in.Under->Activate();
    program->SetUniformi("under", in.Under->GetTextureUnit());
  }

  in.Texture->SetContext(window);
  // Float texels: the framebuffer rounds the blended float value once, as RenderToImage's
  // caller would.
  in.Texture->SetInternalFormat(GL_RGBA32F);
  const int maxSize = std::max(1, vtkTextureObject::GetMaximumTextureSize(window));
  for (int y0 = 0; y0 < height; y0 += maxSize)
  {
    for (int x0 = 0; x0 < width; x0 += maxSize)
    {
      const int tw = std::min(maxSize, width - x0);
      const int th = std::min(maxSize, height - y0);
      const float* texels = rgba;
      if (tw != width || th != height)
      {
        in.Tile.resize(4 * static_cast<std::size_t>(tw) * th);
        for (int j = 0; j < th; ++j)
        {
          const float* row = rgba + 4 * ((static_cast<std::size_t>(y0) + j) * width + x0);
          std::copy(row, row + 4 * tw, in.Tile.data() + 4 * static_cast<std::size_t>(j) * tw);
        }
        texels = in.Tile.data();
      }
      in.Texture->Create2DFromRaw(tw, th, 4, VTK_FLOAT, const_cast<float*>(texels));
      in.Texture->Activate();
      const int tileOrigin[2] = { x0, y0 };
      const int tileSize[2] = { tw, th };
      program->SetUniformi("image", in.Texture->GetTextureUnit());
      program->SetUniform2i("tileOrigin", tileOrigin);
      program->SetUniform2i("tileSize", tileSize);
      in.Quad->Render();
      in.Texture->Deactivate();
    }
  }
  if (blendHere)
  {
    in.Under->Deactivate();
  }
  std::vector<float>().swap(in.Tile);
  return true;
}

//------------------------------------------------------------------------------
bool vtkMERayWindowImage::CopyUnder(vtkOpenGLRenderWindow* window, const int viewport[4])
{
  Internals& in = *this->Internal;
  // The copy reads the read framebuffer: it must be the one drawn into, and single-sampled
  // (a multisampled buffer cannot be copied to a texture).
  GLint draw = 0, read = 0, samples = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw);
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read);
  glGetIntegerv(GL_SAMPLE_BUFFERS, &samples);
  if (draw != read || samples != 0 || viewport[2] <= 0 || viewport[3] <= 0)
  {
    return false;
  }
  in.Under->SetContext(window);
  if (in.Under->GetWidth() != static_cast<unsigned int>(viewport[2]) ||
    in.Under->GetHeight() != static_cast<unsigned int>(viewport[3]))
  {
    in.Under->Allocate2D(viewport[2], viewport[3], 4, VTK_UNSIGNED_CHAR);
  }
  for (int pending = 0; pending < 16 && glGetError() != GL_NO_ERROR; ++pending)
  {
    // errors of earlier calls, not the copy's
  }
  in.Under->Activate();
  in.Under->CopyFromFrameBuffer(viewport[0], viewport[1], 0, 0, viewport[2], viewport[3]);
  in.Under->Deactivate();
  // A framebuffer that cannot be copied (an unusual format) leaves an error: blend in GL.
  return glGetError() == GL_NO_ERROR;
}

//------------------------------------------------------------------------------
void vtkMERayWindowImage::ReleaseGraphicsResources(vtkWindow* win)
{
  Internals& in = *this->Internal;
  in.Texture->ReleaseGraphicsResources(win);
  in.Under->ReleaseGraphicsResources(win);
  if (in.Quad)
  {
    in.Quad->ReleaseGraphicsResources(win);
    in.Quad.reset();
  }
  in.QuadWindow = nullptr;
}

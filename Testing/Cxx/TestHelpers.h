/**
 * @file TestHelpers.h
 * @brief Checks with stated tolerances and small mesh builders shared by the core tests.
 */
#ifndef meray_TestHelpers_h
#define meray_TestHelpers_h

#include "Renderer.h"
#include "TetMesh.h"
#include "TransferFunction.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace meraytest
{
inline int& Failures()
{
  static int failures = 0;
  return failures;
}
inline int& Checks()
{
  static int checks = 0;
  return checks;
}

#define MERAY_CHECK(cond)                                                                          \
  do                                                                                               \
  {                                                                                                \
    ++meraytest::Checks();                                                                         \
    if (!(cond))                                                                                   \
    {                                                                                              \
      ++meraytest::Failures();                                                                     \
      std::printf("FAILED %s:%d: %s\n", __FILE__, __LINE__, #cond);                                \
    }                                                                                              \
  } while (0)

/// |a - b| <= tol * max(1, |b|): relative for large values, absolute near zero.
#define MERAY_CHECK_CLOSE(a, b, tol)                                                               \
  do                                                                                               \
  {                                                                                                \
    ++meraytest::Checks();                                                                         \
    const double va_ = (a), vb_ = (b);                                                             \
    if (!(std::fabs(va_ - vb_) <= (tol) * std::fmax(1.0, std::fabs(vb_))))                         \
    {                                                                                              \
      ++meraytest::Failures();                                                                     \
      std::printf("FAILED %s:%d: %s = %.17g, expected %.17g (tol %g)\n", __FILE__, __LINE__, #a, \
        va_, vb_, (double)(tol));                                                                  \
    }                                                                                              \
  } while (0)

/// Prints the summary line ctest users read and returns the exit code.
inline int Finish(const char* name)
{
  std::printf("%s: %d checks, %d passed, %d failed\n", name, Checks(), Checks() - Failures(),
    Failures());
  return Failures() == 0 ? 0 : 1;
}

/// A structured n x n x n grid of unit cubes, each split into tetrahedra. With `five`, each
/// cube is split into 5 tets (parity alternating so neighbours match), otherwise into the 6
/// tets around its main diagonal.
struct GridMesh
{
  std::vector<double> Points;
  std::vector<std::int64_t> Cells;
  std::vector<double> Scalars;
};

inline GridMesh MakeGrid(int n, bool five, double scale = 1.0, double offset = 0.0)
{
  GridMesh g;
  auto id = [n](int i, int j, int k) { return static_cast<std::int64_t>((k * (n + 1) + j) * (n + 1) + i); };
  for (int k = 0; k <= n; ++k)
  {
    for (int j = 0; j <= n; ++j)
    {
      for (int i = 0; i <= n; ++i)
      {
        g.Points.push_back(offset + scale * i);
        g.Points.push_back(offset + scale * j);
        g.Points.push_back(offset + scale * k);
        g.Scalars.push_back(i + 2.0 * j + 3.0 * k);
      }
    }
  }
  for (int k = 0; k < n; ++k)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i)
      {
        std::int64_t v[8];
        for (int c = 0; c < 8; ++c)
        {
          v[c] = id(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        }
        if (five)
        {
          // Corners by bit pattern (x=1, y=2, z=4). Even cubes use the tet on corners
          // {1,2,4,7} as the centre, odd cubes the mirror {0,3,5,6}.
          static const int even[5][4] = { { 1, 2, 4, 7 }, { 0, 1, 2, 4 }, { 3, 1, 2, 7 },
            { 5, 1, 4, 7 }, { 6, 2, 4, 7 } };
          static const int odd[5][4] = { { 0, 3, 5, 6 }, { 1, 0, 3, 5 }, { 2, 0, 3, 6 },
            { 4, 0, 5, 6 }, { 7, 3, 5, 6 } };
          const auto& t = ((i + j + k) % 2 == 0) ? even : odd;
          for (const auto& tet : t)
          {
            for (int c : tet)
            {
              g.Cells.push_back(v[c]);
            }
          }
        }
        else
        {
          // Six tets sharing the diagonal 0-7, one per monotone path 0 -> 7.
          static const int paths[6][4] = { { 0, 1, 3, 7 }, { 0, 1, 5, 7 }, { 0, 2, 3, 7 },
            { 0, 2, 6, 7 }, { 0, 4, 5, 7 }, { 0, 4, 6, 7 } };
          for (const auto& tet : paths)
          {
            for (int c : tet)
            {
              g.Cells.push_back(v[c]);
            }
          }
        }
      }
    }
  }
  return g;
}

/// A 2-node transfer function: colour ramps black->white, attenuation `tau` constant.
inline meray::TransferFunction ConstantAttenuation(double lo, double hi, double tau)
{
  meray::TransferFunction tf;
  tf.SetColor({ lo, hi }, { 0, 0, 0, 1, 1, 1 }, true);
  tf.SetAttenuation({ lo, hi }, { tau, tau }, true);
  tf.Build();
  return tf;
}

/// A one-pixel parallel view whose single ray is the line x = x0, y = y0 (identity transform).
inline meray::View OrthoRayAt(double x0, double y0)
{
  meray::View v;
  v.Type = meray::Projection::Parallel;
  v.Width = v.Height = 1;
  v.PixelOffset = 0.0;
  v.X0 = x0;
  v.Y0 = y0;
  return v;
}

/// A one-pixel perspective view whose ray leaves the origin with direction (u, v, 1); the data
/// is translated by `shift`.
inline meray::View PerspectiveRayAt(double u, double v, const double shift[3])
{
  meray::View view;
  view.Type = meray::Projection::Perspective;
  view.Width = view.Height = 1;
  view.PixelOffset = 0.0;
  view.X0 = u;
  view.Y0 = v;
  view.DataToView[3] = shift[0];
  view.DataToView[7] = shift[1];
  view.DataToView[11] = shift[2];
  return view;
}

/// Number of vertices two cells share.
inline int SharedVertices(const meray::TetMesh& mesh, std::int64_t a, std::int64_t b)
{
  int shared = 0;
  for (int i = 0; i < 4; ++i)
  {
    for (int j = 0; j < 4; ++j)
    {
      shared += mesh.GetCellPoints(a)[i] == mesh.GetCellPoints(b)[j] ? 1 : 0;
    }
  }
  return shared;
}

} // namespace meraytest

#endif

#include "FrameSetup.h"

#include "Parallel.h"

namespace meray
{

const FaceKeyList& Renderer::EntryFaces(const std::uint64_t* visible) const
{
  return visible ? this->Visible->Faces : this->Mesh->GetBoundaryFaces();
}

const std::uint64_t* Renderer::UpdateVisibility(bool skip, int threads)
{
  Visibility& v = *this->Visible;
  if (!skip)
  {
    return nullptr;
  }
  if (v.Valid && v.Function == this->Function && v.FunctionVersion == this->Function->GetVersion())
  {
    this->Statistics.VisibleCells = v.Count;
    return v.Mask.empty() ? nullptr : v.Mask.data();
  }
  const std::int64_t nCells = this->Mesh->GetNumberOfCells();
  const std::int64_t words = (nCells + 63) / 64;
  v.Mask.assign(words, 0);
  const detail::Context ctx = this->Geometry().Build();
  const TransferFunction& tf = *this->Function;
  // A cell adds nothing when the attenuation is zero over its scalar range: every
  // interpolation used (barycentric, linear between faces, trilinear) stays within the range
  // of its vertices' values. Flat tetrahedra (zero volume on the input coordinates) add no
  // length either, and skipping them keeps their faces out of the entry faces (their
  // orientation is not defined).
  std::vector<std::int64_t> counts(threads, 0);
  ParallelForBlocks(words, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      for (std::int64_t word = begin; word < end; ++word)
      {
        std::uint64_t bits = 0;
        const std::int64_t last = std::min(nCells, 64 * word + 64);
        for (std::int64_t c = 64 * word; c < last; ++c)
        {
          double lo, hi;
          const std::int64_t* cp = ctx.CellPoints(c);
          const int points = ctx.Tetrahedral ? 4 : GetShapeFaces(ctx.Shape(c))->Points;
          if (ctx.CellScalars)
          {
            lo = hi = ctx.Scalar(c);
          }
          else
          {
            lo = hi = ctx.Scalar(cp[0]);
            for (int k = 1; k < points; ++k)
            {
              const double x = ctx.Scalar(cp[k]);
              lo = std::min(lo, x);
              hi = std::max(hi, x);
              if (x != x)
              {
                lo = hi = x; // NaN: never skipped
                break;
              }
            }
          }
          if (tf.IsTransparentOn(lo, hi))
          {
            continue;
          }
          if (points == 4 && ctx.Shape(c) == ShapeTetra && ctx.IsFlatTetra(c))
          {
            continue;
          }
          bits |= std::uint64_t(1) << (c & 63);
        }
        v.Mask[word] = bits;
        counts[thread] += __builtin_popcountll(bits);
      }
    });
  v.Count = 0;
  for (std::int64_t n : counts)
  {
    v.Count += n;
  }
  if (v.Count == nCells)
  {
    // Nothing to skip: walk with the mesh's own boundary and no mask test.
    v.Mask = std::vector<std::uint64_t>();
    v.Faces.Clear();
    return this->FinishVisibility();
  }
  // The faces rays enter the visible cells through: theirs that are on the mesh's boundary or
  // shared with a skipped cell (both triangles of a quadrilateral), in increasing order.
  std::vector<std::vector<FaceKey>> perThread(threads);
  const std::uint64_t* mask = v.Mask.data();
  detail::Context visibleCtx = ctx;
  const std::int64_t stride = ctx.KeyStride;
  visibleCtx.Visible = mask;
  ParallelForBlocks(nCells, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      std::vector<FaceKey>& faces = perThread[thread];
      for (std::int64_t c = begin; c < end; ++c)
      {
        if (!visibleCtx.IsVisible(c))
        {
          continue;
        }
        const ShapeFaces& shape = *GetShapeFaces(ctx.Shape(c));
        for (int t = 0; t < TriangleSlots(shape); ++t)
        {
          int f, part;
          if (!SlotTriangle(shape, t, f, part))
          {
            continue;
          }
          const std::int64_t n = ctx.Neighbor(c, f);
          if (n < 0 || !visibleCtx.IsVisible(n))
          {
            faces.push_back(c * stride + t);
          }
        }
      }
    });
  std::vector<const std::vector<FaceKey>*> parts;
  for (const auto& list : perThread)
  {
    parts.push_back(&list);
  }
  v.Faces.Join(parts);
  return this->FinishVisibility();
}

const std::uint64_t* Renderer::FinishVisibility()
{
  Visibility& v = *this->Visible;
  v.Valid = true;
  v.Function = this->Function;
  v.FunctionVersion = this->Function->GetVersion();
  this->Statistics.RebuiltVisibility = true;
  this->Statistics.VisibleCells = v.Count;
  return v.Mask.empty() ? nullptr : v.Mask.data();
}

} // namespace meray

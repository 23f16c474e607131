#include "Visibility.h"

#include "Parallel.h"

namespace meray
{
namespace detail
{

const std::uint64_t* Visibility::Update(const Context& ctx, int threads, bool& rebuilt)
{
  rebuilt = false;
  if (this->Valid && this->Function == ctx.Function &&
    this->FunctionVersion == ctx.Function->GetVersion())
  {
    return this->Mask.empty() ? nullptr : this->Mask.data();
  }
  rebuilt = true;
  this->Valid = false; // until the mask and faces are whole (the allocations may throw)
  const std::int64_t nCells = ctx.NumberOfCells;
  const std::int64_t words = (nCells + 63) / 64;
  this->Mask.assign(words, 0);
  const TransferFunction& tf = *ctx.Function;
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
        this->Mask[word] = bits;
        counts[thread] += __builtin_popcountll(bits);
      }
    });
  this->Count = 0;
  for (std::int64_t n : counts)
  {
    this->Count += n;
  }
  if (this->Count == nCells)
  {
    // Nothing to skip: walk with the mesh's own boundary and no mask test.
    this->Mask = std::vector<std::uint64_t>();
    this->Faces.Clear();
  }
  else
  {
    this->FindEntryFaces(ctx, threads);
  }
  this->Valid = true;
  this->Function = ctx.Function;
  this->FunctionVersion = ctx.Function->GetVersion();
  return this->Mask.empty() ? nullptr : this->Mask.data();
}

void Visibility::FindEntryFaces(const Context& ctx, int threads)
{
  // Theirs that are on the mesh's boundary or shared with a skipped cell (both triangles of a
  // quadrilateral), in increasing order.
  const std::int64_t nCells = ctx.NumberOfCells;
  std::vector<std::vector<FaceKey>> perThread(threads);
  Context visibleCtx = ctx;
  const std::int64_t stride = ctx.KeyStride;
  visibleCtx.Visible = this->Mask.data();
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
  this->Faces.Join(perThread);
}

} // namespace detail
} // namespace meray

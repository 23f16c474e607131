#include "ExactPredicates.h"

#include <cmath>

namespace meray
{
namespace
{
// Error-free transformation a + b = x + y (Knuth's two-sum; needs strict IEEE arithmetic).
inline void TwoSum(double a, double b, double& x, double& y)
{
  x = a + b;
  const double bVirtual = x - a;
  const double aVirtual = x - bVirtual;
  y = (a - aVirtual) + (b - bVirtual);
}

// Error-free transformation a * b = x + y (one FMA gives the exact low part).
inline void TwoProduct(double a, double b, double& x, double& y)
{
  x = a * b;
  y = std::fma(a, b, -x);
}

// Adds b to the nonoverlapping, increasing expansion h[0..n) in place (Shewchuk's
// Grow-Expansion with zero elimination); returns the new length. The running sum is
// eliminated too when it cancels to zero: the top component must be the largest non-zero one,
// or the sign read from it would be 0 while the lower components are not.
inline int GrowExpansion(double* h, int n, double b)
{
  double q = b;
  int out = 0;
  for (int i = 0; i < n; ++i)
  {
    double sum, error;
    TwoSum(q, h[i], sum, error);
    q = sum;
    if (error != 0.0)
    {
      h[out++] = error;
    }
  }
  if (q != 0.0 || out == 0)
  {
    h[out++] = q;
  }
  return out;
}

inline int SignOf(double x)
{
  return (x > 0.0) - (x < 0.0);
}

// Sign of a - b for doubles: a comparison is exact.
inline int SignOfDifference(double a, double b)
{
  return (a > b) - (a < b);
}
} // namespace

int ExactSignOfSumOfProducts(const double (*factors)[3], int numberOfTerms, double* value)
{
  // Each triple product expands exactly to four doubles; at most 24 terms (96 components)
  // are ever summed, and the expansion never holds more components than were added.
  double expansion[4 * 32];
  int length = 0;
  for (int i = 0; i < numberOfTerms; ++i)
  {
    double p, pLow;
    TwoProduct(factors[i][0], factors[i][1], p, pLow);
    double parts[4];
    TwoProduct(p, factors[i][2], parts[0], parts[1]);
    TwoProduct(pLow, factors[i][2], parts[2], parts[3]);
    for (double part : parts)
    {
      if (part != 0.0)
      {
        length = GrowExpansion(expansion, length, part);
      }
    }
  }
  if (value)
  {
    // Summed from the smallest component up: within about an ulp of the exact sum.
    double sum = 0.0;
    for (int i = 0; i < length; ++i)
    {
      sum += expansion[i];
    }
    *value = sum;
  }
  // The largest component of a nonoverlapping expansion decides its sign.
  return length == 0 ? 0 : SignOf(expansion[length - 1]);
}

int Orient2DSign(const double* a, const double* b, const double* c, double& value)
{
  const double left = (a[0] - c[0]) * (b[1] - c[1]);
  const double right = (a[1] - c[1]) * (b[0] - c[0]);
  value = left - right;
  const double bound = Orient2DBound * (std::fabs(left) + std::fabs(right));
  if (value > bound || -value > bound)
  {
    return SignOf(value);
  }
  // (a-c)x(b-c) expanded into six exact products; the c0*c1 terms cancel.
  const double terms[6][3] = { { a[0], b[1], 1.0 }, { -a[0], c[1], 1.0 }, { -c[0], b[1], 1.0 },
    { -a[1], b[0], 1.0 }, { a[1], c[0], 1.0 }, { c[1], b[0], 1.0 } };
  return ExactSignOfSumOfProducts(terms, 6);
}

namespace
{
// Appends the six triple products of det[p, q, r] with the given sign to `terms`.
int AppendDet3Terms(
  double (*terms)[3], int n, const double* p, const double* q, const double* r, double sign)
{
  const double t[6][3] = { { p[0], q[1], r[2] }, { -p[0], q[2], r[1] }, { p[1], q[2], r[0] },
    { -p[1], q[0], r[2] }, { p[2], q[0], r[1] }, { -p[2], q[1], r[0] } };
  for (const auto& term : t)
  {
    terms[n][0] = sign * term[0];
    terms[n][1] = term[1];
    terms[n][2] = term[2];
    ++n;
  }
  return n;
}
} // namespace

int Orient3DSign(const double* a, const double* b, const double* c, const double* d)
{
  const double bx = b[0] - a[0], by = b[1] - a[1], bz = b[2] - a[2];
  const double cx = c[0] - a[0], cy = c[1] - a[1], cz = c[2] - a[2];
  const double dx = d[0] - a[0], dy = d[1] - a[1], dz = d[2] - a[2];
  const double m1 = cy * dz - cz * dy;
  const double m2 = cz * dx - cx * dz;
  const double m3 = cx * dy - cy * dx;
  const double det = bx * m1 + by * m2 + bz * m3;
  const double permanent = std::fabs(bx) * (std::fabs(cy * dz) + std::fabs(cz * dy)) +
    std::fabs(by) * (std::fabs(cz * dx) + std::fabs(cx * dz)) +
    std::fabs(bz) * (std::fabs(cx * dy) + std::fabs(cy * dx));
  const double bound = Orient3DBound * permanent;
  if (det > bound || -det > bound)
  {
    return SignOf(det);
  }
  // det[b-a, c-a, d-a] = det[b,c,d] - det[a,c,d] + det[a,b,d] - det[a,b,c], all exact.
  double terms[24][3];
  int n = 0;
  n = AppendDet3Terms(terms, n, b, c, d, 1.0);
  n = AppendDet3Terms(terms, n, a, c, d, -1.0);
  n = AppendDet3Terms(terms, n, a, b, d, 1.0);
  n = AppendDet3Terms(terms, n, a, b, c, -1.0);
  return ExactSignOfSumOfProducts(terms, n);
}

int Det3Sign(const double* p, const double* q, const double* r, double& value)
{
  const double m1 = q[1] * r[2] - q[2] * r[1];
  const double m2 = q[2] * r[0] - q[0] * r[2];
  const double m3 = q[0] * r[1] - q[1] * r[0];
  value = p[0] * m1 + p[1] * m2 + p[2] * m3;
  const double permanent = std::fabs(p[0]) * (std::fabs(q[1] * r[2]) + std::fabs(q[2] * r[1])) +
    std::fabs(p[1]) * (std::fabs(q[2] * r[0]) + std::fabs(q[0] * r[2])) +
    std::fabs(p[2]) * (std::fabs(q[0] * r[1]) + std::fabs(q[1] * r[0]));
  const double bound = Det3Bound * permanent;
  if (value > bound || -value > bound)
  {
    return SignOf(value);
  }
  double terms[6][3];
  const int n = AppendDet3Terms(terms, 0, p, q, r, 1.0);
  return ExactSignOfSumOfProducts(terms, n);
}

namespace
{
// Error-free a + b = x + y for |a| >= |b| (or a == 0).
inline void FastTwoSum(double a, double b, double& x, double& y)
{
  x = a + b;
  y = b - (x - a);
}

// A nonoverlapping, increasing expansion of bounded length, for the predicates whose terms are
// too many (a cell's volume) or of too high a degree (crossing depths: products of five
// coordinates) for ExactSignOfSumOfProducts. Compressed whenever it fills up (Shewchuk's
// Compress: the exact value is kept, the length bounded by the exponent range, ~40).
struct Expansion
{
  static constexpr int Capacity = 512;
  double C[Capacity];
  int N = 0;
  bool Full = false; // could not hold its value: the sign is unknown

  void Add(double x)
  {
    if (x == 0.0)
    {
      return;
    }
    if (this->N >= Capacity - 1)
    {
      this->Compress();
      if (this->N >= Capacity - 1)
      {
        this->Full = true;
        return;
      }
    }
    this->N = GrowExpansion(this->C, this->N, x);
  }
  void AddProduct(double a, double b)
  {
    double x, y;
    TwoProduct(a, b, x, y);
    this->Add(y);
    this->Add(x);
  }
  void AddProduct(double a, double b, double c)
  {
    double p, pLow, parts[4];
    TwoProduct(a, b, p, pLow);
    TwoProduct(p, c, parts[0], parts[1]);
    TwoProduct(pLow, c, parts[2], parts[3]);
    for (double part : parts)
    {
      this->Add(part);
    }
  }
  // this += sign * a * b.
  void AddProduct(const Expansion& a, const Expansion& b, double sign)
  {
    for (int i = 0; i < a.N; ++i)
    {
      for (int j = 0; j < b.N; ++j)
      {
        this->AddProduct(sign * a.C[i], b.C[j]);
      }
    }
    this->Full = this->Full || a.Full || b.Full;
  }
  void Compress()
  {
    if (this->N < 2)
    {
      return;
    }
    double* h = this->C;
    int bottom = this->N - 1;
    double q = h[bottom];
    for (int i = this->N - 2; i >= 0; --i)
    {
      double sum, error;
      FastTwoSum(q, h[i], sum, error);
      if (error != 0.0)
      {
        h[bottom--] = sum;
        q = error;
      }
      else
      {
        q = sum;
      }
    }
    int top = 0;
    for (int i = bottom + 1; i < this->N; ++i)
    {
      double sum, error;
      FastTwoSum(h[i], q, sum, error);
      if (error != 0.0)
      {
        h[top++] = error;
      }
      q = sum;
    }
    h[top] = q;
    this->N = q != 0.0 || top > 0 ? top + 1 : 0;
  }
  int Sign() const { return this->N == 0 ? 0 : SignOf(this->C[this->N - 1]); }
};

// The six triple products of det[p, q, r] (sign +1 or -1) added to `e`.
void AddDet3(Expansion& e, const double* p, const double* q, const double* r, double sign)
{
  double terms[6][3];
  AppendDet3Terms(terms, 0, p, q, r, sign);
  for (const auto& t : terms)
  {
    e.AddProduct(t[0], t[1], t[2]);
  }
}

// n . w for n = a x b + b x c + c x a (twice the triangle's vector area) and w = (wx, wy, wz),
// times `sign`, added to `e` (a zero component of w adds nothing).
void AddNormalDot(Expansion& e, const double* a, const double* b, const double* c, double wx,
  double wy, double wz, double sign)
{
  const double* corners[3] = { a, b, c };
  for (int k = 0; k < 3; ++k)
  {
    const double* u = corners[k];
    const double* v = corners[(k + 1) % 3];
    // (u x v) . w
    e.AddProduct(sign * wx, u[1], v[2]);
    e.AddProduct(-sign * wx, u[2], v[1]);
    e.AddProduct(sign * wy, u[2], v[0]);
    e.AddProduct(-sign * wy, u[0], v[2]);
    e.AddProduct(sign * wz, u[0], v[1]);
    e.AddProduct(-sign * wz, u[1], v[0]);
  }
}

// The crossing depth of the ray with the plane of (a, b, c) as P / Q (see
// CompareCrossingDepths), both compressed.
void CrossingDepth(bool perspective, double p, double q, const double* a, const double* b,
  const double* c, Expansion& numerator, Expansion& denominator)
{
  AddDet3(numerator, a, b, c, 1.0);
  if (perspective)
  {
    AddNormalDot(denominator, a, b, c, p, q, 1.0, 1.0);
  }
  else
  {
    AddNormalDot(numerator, a, b, c, p, q, 0.0, -1.0);
    AddNormalDot(denominator, a, b, c, 0.0, 0.0, 1.0, 1.0);
  }
  numerator.Compress();
  denominator.Compress();
}
} // namespace

int SurfaceVolumeSign(const double* o, const double* const* corners, int count, double& value)
{
  double volume = 0.0, permanent = 0.0;
  for (int t = 0; t < count; ++t)
  {
    const double* a = corners[3 * t];
    const double* b = corners[3 * t + 1];
    const double* c = corners[3 * t + 2];
    const double ax = a[0] - o[0], ay = a[1] - o[1], az = a[2] - o[2];
    const double bx = b[0] - o[0], by = b[1] - o[1], bz = b[2] - o[2];
    const double cx = c[0] - o[0], cy = c[1] - o[1], cz = c[2] - o[2];
    volume += ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
    permanent += std::fabs(ax) * (std::fabs(by * cz) + std::fabs(bz * cy)) +
      std::fabs(ay) * (std::fabs(bz * cx) + std::fabs(bx * cz)) +
      std::fabs(az) * (std::fabs(bx * cy) + std::fabs(by * cx));
  }
  value = volume;
  // Each determinant is an orient3d (its bound per unit permanent); summing `count` of them
  // adds at most one rounding of the running sum each, and the running sum never exceeds the
  // permanent summed so far.
  const double bound = (Orient3DBound + (count + 2) * Epsilon) * permanent;
  if (volume > bound || -volume > bound)
  {
    return SignOf(volume);
  }
  Expansion exact;
  for (int t = 0; t < count; ++t)
  {
    AddDet3(exact, corners[3 * t], corners[3 * t + 1], corners[3 * t + 2], 1.0);
  }
  exact.Compress();
  return exact.Full ? SignOf(volume) : exact.Sign();
}

int CompareCrossingDepths(bool perspective, double p, double q, const double* const* t1, double v1,
  const double* const* t2, double v2)
{
  Expansion p1, q1, p2, q2;
  if (t1)
  {
    CrossingDepth(perspective, p, q, t1[0], t1[1], t1[2], p1, q1);
  }
  else
  {
    p1.Add(v1);
    q1.Add(1.0);
  }
  if (t2)
  {
    CrossingDepth(perspective, p, q, t2[0], t2[1], t2[2], p2, q2);
  }
  else
  {
    p2.Add(v2);
    q2.Add(1.0);
  }
  const int s1 = q1.Sign(), s2 = q2.Sign();
  if (s1 == 0 || s2 == 0 || q1.Full || q2.Full)
  {
    return 2;
  }
  Expansion difference;
  difference.AddProduct(p1, q2, 1.0);
  difference.AddProduct(p2, q1, -1.0);
  difference.Compress();
  return difference.Full ? 2 : difference.Sign() * s1 * s2;
}

int CompareCrossingDepths(bool perspective, double p, double q, const double* a1, const double* b1,
  const double* c1, const double* a2, const double* b2, const double* c2)
{
  const double* t1[3] = { a1, b1, c1 };
  const double* t2[3] = { a2, b2, c2 };
  return CompareCrossingDepths(perspective, p, q, t1, 0.0, t2, 0.0);
}

namespace
{
// Last resort for a zero-length edge (two distinct vertices at the same coordinates): an
// antisymmetric order by vertex id.
inline int IdOrder(std::int64_t aId, std::int64_t bId)
{
  return aId < bId ? 1 : -1;
}

// Double-double arithmetic (a value as an unevaluated sum hi + lo, |lo| <= ulp(hi) / 2) for
// side values whose sign is already certain but whose double value is not accurate enough
// (SideRefineFactor): each operation below is accurate to a few eps^2 of its operands'
// magnitude, far below the filter bound that |value| exceeds there, so the rounded result is
// within about an ulp of the exact value, at a small fraction of the expansions' cost.
struct DoubleDouble
{
  double Hi, Lo;
};

inline DoubleDouble Renormalized(double hi, double lo)
{
  const double sum = hi + lo;
  return DoubleDouble{ sum, lo - (sum - hi) };
}

inline DoubleDouble Product(double a, double b)
{
  DoubleDouble p;
  TwoProduct(a, b, p.Hi, p.Lo);
  return p;
}

inline DoubleDouble Difference(double a, double b)
{
  DoubleDouble d;
  TwoSum(a, -b, d.Hi, d.Lo);
  return d;
}

inline DoubleDouble Sum(const DoubleDouble& a, const DoubleDouble& b)
{
  double hi, lo;
  TwoSum(a.Hi, b.Hi, hi, lo);
  return Renormalized(hi, lo + (a.Lo + b.Lo));
}

inline DoubleDouble Negated(const DoubleDouble& a)
{
  return DoubleDouble{ -a.Hi, -a.Lo };
}

inline DoubleDouble Product(const DoubleDouble& a, const DoubleDouble& b)
{
  double hi, lo;
  TwoProduct(a.Hi, b.Hi, hi, lo);
  return Renormalized(hi, lo + (a.Hi * b.Lo + a.Lo * b.Hi));
}

inline DoubleDouble Product(const DoubleDouble& a, double b)
{
  double hi, lo;
  TwoProduct(a.Hi, b, hi, lo);
  return Renormalized(hi, lo + a.Lo * b);
}
} // namespace

int OrthoSideExact(const double* a, const double* b, std::int64_t aId, std::int64_t bId, double ox,
  double oy, double bound, double& value, PredicateCounters& counters)
{
  if (const int sign = FilteredSign(value, bound))
  {
    // Only the value needs refining: (a - o) x (b - o) in double-double.
    ++counters.RefinedValues;
    const DoubleDouble ax = Difference(a[0], ox), ay = Difference(a[1], oy);
    const DoubleDouble bx = Difference(b[0], ox), by = Difference(b[1], oy);
    const DoubleDouble refined = Sum(Product(ax, by), Negated(Product(ay, bx)));
    value = refined.Hi + refined.Lo;
    return sign;
  }
  ++counters.ExactCalls;
  // (a - o) x (b - o) expanded into six exact products (the ox oy terms cancel).
  const double terms[6][3] = { { a[0], b[1], 1.0 }, { -a[0], oy, 1.0 }, { -ox, b[1], 1.0 },
    { -a[1], b[0], 1.0 }, { a[1], ox, 1.0 }, { oy, b[0], 1.0 } };
  int sign = ExactSignOfSumOfProducts(terms, 6, &value);
  if (sign != 0)
  {
    return sign;
  }
  // The ray meets the line of the edge exactly: follow the perturbation polynomial
  // (see the file comment of ExactPredicates.h) term by term. Every term is a comparison.
  ++counters.SymbolicTies;
  value = 0.0;
  if ((sign = SignOfDifference(a[1], b[1])) != 0) // eps^1: a_y - b_y
  {
    return sign;
  }
  if ((sign = SignOfDifference(b[0], a[0])) != 0) // eps^2: b_x - a_x
  {
    return sign;
  }
  // The edge is parallel to the ray. eps^4: (a_y - o_y) (b_z - a_z).
  sign = SignOfDifference(a[1], oy) * SignOfDifference(b[2], a[2]);
  if (sign != 0)
  {
    return sign;
  }
  if ((sign = SignOfDifference(a[2], b[2])) != 0) // eps^6: a_z - b_z
  {
    return sign;
  }
  return IdOrder(aId, bId);
}

int PerspectiveSideExact(const double* a, const double* b, std::int64_t aId, std::int64_t bId,
  double u, double v, double bound, double& value, PredicateCounters& counters)
{
  if (const int sign = FilteredSign(value, bound))
  {
    // Only the value needs refining: u (a x b)_x + v (a x b)_y + (a x b)_z in double-double.
    ++counters.RefinedValues;
    const DoubleDouble cx = Sum(Product(a[1], b[2]), Negated(Product(a[2], b[1])));
    const DoubleDouble cy = Sum(Product(a[2], b[0]), Negated(Product(a[0], b[2])));
    const DoubleDouble cz = Sum(Product(a[0], b[1]), Negated(Product(a[1], b[0])));
    const DoubleDouble refined = Sum(Sum(Product(cx, u), Product(cy, v)), cz);
    value = refined.Hi + refined.Lo;
    return sign;
  }
  ++counters.ExactCalls;
  const double d[3] = { u, v, 1.0 };
  double terms[6][3];
  AppendDet3Terms(terms, 0, d, a, b, 1.0);
  int sign = ExactSignOfSumOfProducts(terms, 6, &value);
  if (sign != 0)
  {
    return sign;
  }
  ++counters.SymbolicTies;
  value = 0.0;
  // eps^1: d_y w_z - d_z w_y with w = b - a.
  {
    const double t[4][3] = { { v, b[2], 1.0 }, { -v, a[2], 1.0 }, { -b[1], 1.0, 1.0 },
      { a[1], 1.0, 1.0 } };
    if ((sign = ExactSignOfSumOfProducts(t, 4)) != 0)
    {
      return sign;
    }
  }
  // eps^2: d_z w_x - d_x w_z.
  {
    const double t[4][3] = { { b[0], 1.0, 1.0 }, { -a[0], 1.0, 1.0 }, { -u, b[2], 1.0 },
      { u, a[2], 1.0 } };
    if ((sign = ExactSignOfSumOfProducts(t, 4)) != 0)
    {
      return sign;
    }
  }
  // eps^4: (a x b)_x.
  {
    const double t[2][3] = { { a[1], b[2], 1.0 }, { -a[2], b[1], 1.0 } };
    if ((sign = ExactSignOfSumOfProducts(t, 2)) != 0)
    {
      return sign;
    }
  }
  if ((sign = SignOfDifference(a[2], b[2])) != 0) // eps^6: -w_z
  {
    return sign;
  }
  return IdOrder(aId, bId);
}

} // namespace meray

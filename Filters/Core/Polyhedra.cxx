#include "Polyhedra.h"

#include "ExactPredicates.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <utility>

namespace meray
{

namespace
{
using Face = std::vector<std::int64_t>;

// The face with consecutive repeats dropped (a VTK face stream may close its cycle).
Face Cleaned(const Face& face)
{
  Face out;
  for (std::int64_t id : face)
  {
    if (out.empty() || out.back() != id)
    {
      out.push_back(id);
    }
  }
  while (out.size() > 1 && out.front() == out.back())
  {
    out.pop_back();
  }
  return out;
}

// Turns the faces so that every edge is crossed once each way; false when some edge is not
// in exactly two faces, or the faces cannot be oriented alike (a one-sided surface).
bool Orient(std::vector<Face>& faces, std::string& why)
{
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<int>> edges;
  for (int f = 0; f < static_cast<int>(faces.size()); ++f)
  {
    const Face& q = faces[f];
    for (std::size_t k = 0; k < q.size(); ++k)
    {
      const std::int64_t a = q[k], b = q[(k + 1) % q.size()];
      edges[{ std::min(a, b), std::max(a, b) }].push_back(f);
    }
  }
  for (const auto& [edge, users] : edges)
  {
    if (users.size() != 2 || users[0] == users[1])
    {
      std::ostringstream msg;
      msg << "its edge (" << edge.first << ", " << edge.second << ") is in " << users.size()
          << " face" << (users.size() == 1 ? "" : "s") << " (a closed surface has 2)";
      why = msg.str();
      return false;
    }
  }
  // Whether face f runs from a to b.
  auto runs = [&](int f, std::int64_t a, std::int64_t b)
  {
    const Face& q = faces[f];
    for (std::size_t k = 0; k < q.size(); ++k)
    {
      if (q[k] == a && q[(k + 1) % q.size()] == b)
      {
        return true;
      }
    }
    return false;
  };
  std::vector<int> state(faces.size(), 0); // 0 unseen, 1 oriented
  std::vector<int> stack;
  for (int start = 0; start < static_cast<int>(faces.size()); ++start)
  {
    if (state[start])
    {
      continue;
    }
    state[start] = 1;
    stack.push_back(start);
    while (!stack.empty())
    {
      const int f = stack.back();
      stack.pop_back();
      const Face q = faces[f];
      for (std::size_t k = 0; k < q.size(); ++k)
      {
        const std::int64_t a = q[k], b = q[(k + 1) % q.size()];
        const auto& users = edges[{ std::min(a, b), std::max(a, b) }];
        const int g = users[0] == f ? users[1] : users[0];
        if (!state[g])
        {
          if (runs(g, a, b))
          {
            std::reverse(faces[g].begin(), faces[g].end());
          }
          state[g] = 1;
          stack.push_back(g);
        }
        else if (runs(g, a, b))
        {
          why = "its faces cannot be oriented alike (a one-sided surface)";
          return false;
        }
      }
    }
  }
  return true;
}
using Points = std::map<std::int64_t, std::array<double, 3>>;

// Appends the triangles of face q, in its orientation: the fan from its smallest id where that
// fan covers the face once (every triangle turns the face's way: always for a convex face),
// else ears clipped from the face's cycle in a canonical order (from the smallest id towards
// the smaller of its neighbours), so that the two cells of a face, which list it in opposite
// orientations and from any vertex, triangulate it alike.
void Triangulate(const Face& q, const Points& xyz, std::vector<std::int64_t>& out)
{
  const std::size_t n = q.size();
  const std::size_t m = std::min_element(q.begin(), q.end()) - q.begin();
  // The canonical cycle and its (Newell) normal.
  const bool forward = q[(m + 1) % n] < q[(m + n - 1) % n];
  std::vector<std::int64_t> cycle(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    cycle[k] = q[forward ? (m + k) % n : (m + n - k) % n];
  }
  double normal[3] = { 0.0, 0.0, 0.0 };
  for (std::size_t k = 0; k < n; ++k)
  {
    const auto& a = xyz.at(cycle[k]);
    const auto& b = xyz.at(cycle[(k + 1) % n]);
    normal[0] += (a[1] - b[1]) * (a[2] + b[2]);
    normal[1] += (a[2] - b[2]) * (a[0] + b[0]);
    normal[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  auto turn = [&](std::int64_t i, std::int64_t j, std::int64_t k)
  {
    const auto &a = xyz.at(i), &b = xyz.at(j), &c = xyz.at(k);
    const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
    return normal[0] * (u[1] * v[2] - u[2] * v[1]) + normal[1] * (u[2] * v[0] - u[0] * v[2]) +
      normal[2] * (u[0] * v[1] - u[1] * v[0]);
  };
  // Oriented like q: the canonical cycle runs the other way when !forward.
  auto emit = [&](std::int64_t a, std::int64_t b, std::int64_t c)
  {
    if (forward)
    {
      out.insert(out.end(), { a, b, c });
    }
    else
    {
      out.insert(out.end(), { a, c, b });
    }
  };
  bool fan = true;
  for (std::size_t i = 1; i + 1 < n && fan; ++i)
  {
    fan = turn(cycle[0], cycle[i], cycle[i + 1]) > 0.0;
  }
  if (fan || n == 3)
  {
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
      emit(cycle[0], cycle[i], cycle[i + 1]);
    }
    return;
  }
  // An ear (a, b, c) turns the face's way and holds no other vertex of what is left.
  std::vector<std::int64_t> left = cycle;
  while (left.size() > 3)
  {
    const std::size_t size = left.size();
    std::size_t ear = 0;
    for (; ear < size; ++ear)
    {
      const std::int64_t a = left[(ear + size - 1) % size], b = left[ear],
                         c = left[(ear + 1) % size];
      bool empty = turn(a, b, c) > 0.0;
      for (std::size_t k = 0; k < size && empty; ++k)
      {
        const std::int64_t p = left[k];
        empty = p == a || p == b || p == c ||
          !(turn(a, b, p) >= 0.0 && turn(b, c, p) >= 0.0 && turn(c, a, p) >= 0.0);
      }
      if (empty)
      {
        break;
      }
    }
    if (ear == size)
    {
      ear = 0; // no ear (a degenerate face): the rest as a fan, which the cones then judge
    }
    emit(left[(ear + size - 1) % size], left[ear], left[(ear + 1) % size]);
    left.erase(left.begin() + static_cast<std::ptrdiff_t>(ear));
  }
  emit(left[0], left[1], left[2]);
}
} // namespace

double PolyhedronMean(
  const std::int64_t* ids, std::size_t n, const std::function<double(std::int64_t)>& value)
{
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k)
  {
    sum += value(ids[k]);
  }
  return sum / static_cast<double>(n);
}

bool DecomposePolyhedron(const std::vector<std::vector<std::int64_t>>& input,
  const std::function<void(std::int64_t, double*)>& point, std::vector<std::int64_t>& tets,
  std::vector<std::int64_t>& centre, std::string& why)
{
  centre.clear();
  std::vector<Face> faces;
  for (const Face& face : input)
  {
    Face q = Cleaned(face);
    Face sorted = q;
    std::sort(sorted.begin(), sorted.end());
    if (q.size() < 3 || std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    {
      why = "a face has fewer than three distinct points, or meets a point twice";
      return false;
    }
    faces.push_back(std::move(q));
  }
  if (faces.size() < 4 || !Orient(faces, why))
  {
    if (faces.size() < 4)
    {
      why = "it has fewer than four faces";
    }
    return false;
  }
  std::map<std::int64_t, std::array<double, 3>> xyz;
  for (const Face& q : faces)
  {
    for (std::int64_t id : q)
    {
      if (!xyz.count(id))
      {
        std::array<double, 3> p;
        point(id, p.data());
        xyz[id] = p;
      }
    }
  }
  for (const auto& [id, p] : xyz)
  {
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])))
    {
      why = "a vertex has NaN or infinite coordinates";
      return false;
    }
  }
  std::vector<std::int64_t> triangles;
  for (const Face& q : faces)
  {
    Triangulate(q, xyz, triangles);
  }
  // The orientation of the surface: the sign of its enclosed volume.
  const double* origin = xyz.begin()->second.data();
  double volume = 0.0, scale = 0.0;
  for (std::size_t t = 0; t < triangles.size(); t += 3)
  {
    const double* a = xyz[triangles[t]].data();
    const double* b = xyz[triangles[t + 1]].data();
    const double* c = xyz[triangles[t + 2]].data();
    double u[3], v[3], w[3];
    for (int k = 0; k < 3; ++k)
    {
      u[k] = a[k] - origin[k], v[k] = b[k] - origin[k], w[k] = c[k] - origin[k];
    }
    const double det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
      u[2] * (v[0] * w[1] - v[1] * w[0]);
    volume += det;
    scale += std::fabs(det);
  }
  if (!(std::fabs(volume) > 1e-12 * scale))
  {
    why = "it encloses no volume";
    return false;
  }
  const int orientation = volume > 0.0 ? 1 : -1;
  // Whether every cone from `apex` (skipping the triangles that hold `id`) has the
  // polyhedron's orientation, and some cone has volume.
  auto starShaped = [&](const double* apex, std::int64_t id)
  {
    bool any = false;
    for (std::size_t t = 0; t < triangles.size(); t += 3)
    {
      if (triangles[t] == id || triangles[t + 1] == id || triangles[t + 2] == id)
      {
        continue;
      }
      const int s = Orient3DSign(apex, xyz[triangles[t]].data(), xyz[triangles[t + 1]].data(),
        xyz[triangles[t + 2]].data());
      if (s != 0 && s != orientation)
      {
        return false;
      }
      any = any || s != 0;
    }
    return any;
  };
  auto cones = [&](std::int64_t id)
  {
    for (std::size_t t = 0; t < triangles.size(); t += 3)
    {
      if (triangles[t] != id && triangles[t + 1] != id && triangles[t + 2] != id)
      {
        tets.insert(tets.end(), { triangles[t], triangles[t + 1], triangles[t + 2], id });
      }
    }
  };
  for (const auto& [apex, p] : xyz) // increasing ids
  {
    if (starShaped(p.data(), apex))
    {
      cones(apex);
      return true;
    }
  }
  for (const auto& [id, p] : xyz)
  {
    centre.push_back(id);
  }
  double mean[3];
  for (int k = 0; k < 3; ++k)
  {
    mean[k] = PolyhedronMean(
      centre.data(), centre.size(), [&](std::int64_t id) { return xyz[id][k]; });
  }
  if (starShaped(mean, PolyhedronCentre))
  {
    cones(PolyhedronCentre);
    return true;
  }
  centre.clear();
  why = "it is star-shaped from none of its vertices, nor from its centre";
  return false;
}

} // namespace meray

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
} // namespace

bool DecomposePolyhedron(const std::vector<std::vector<std::int64_t>>& input,
  const std::function<void(std::int64_t, double*)>& point, std::vector<std::int64_t>& tets,
  std::string& why)
{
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
  // The fans from each face's smallest id, in the face's orientation.
  std::vector<std::int64_t> triangles;
  for (const Face& q : faces)
  {
    const std::size_t n = q.size();
    const std::size_t m = std::min_element(q.begin(), q.end()) - q.begin();
    for (std::size_t i = 1; i + 1 < n; ++i)
    {
      triangles.insert(triangles.end(), { q[m], q[(m + i) % n], q[(m + i + 1) % n] });
    }
  }
  std::map<std::int64_t, std::array<double, 3>> xyz;
  for (std::int64_t id : triangles)
  {
    if (!xyz.count(id))
    {
      std::array<double, 3> p;
      point(id, p.data());
      xyz[id] = p;
    }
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
  for (const auto& [apex, p] : xyz) // increasing ids
  {
    bool star = true, any = false;
    for (std::size_t t = 0; t < triangles.size() && star; t += 3)
    {
      if (triangles[t] == apex || triangles[t + 1] == apex || triangles[t + 2] == apex)
      {
        continue;
      }
      const int s = Orient3DSign(
        p.data(), xyz[triangles[t]].data(), xyz[triangles[t + 1]].data(), xyz[triangles[t + 2]].data());
      star = s == 0 || s == orientation;
      any = any || s != 0;
    }
    if (!star || !any)
    {
      continue;
    }
    for (std::size_t t = 0; t < triangles.size(); t += 3)
    {
      if (triangles[t] != apex && triangles[t + 1] != apex && triangles[t + 2] != apex)
      {
        tets.insert(tets.end(), { triangles[t], triangles[t + 1], triangles[t + 2], apex });
      }
    }
    return true;
  }
  why = "it is star-shaped from none of its vertices";
  return false;
}

} // namespace meray

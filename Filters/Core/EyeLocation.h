/**
 * @file EyeLocation.h
 * @brief The cells holding a perspective eye, where its rays start (internal to the renderer).
 */
#ifndef meray_EyeLocation_h
#define meray_EyeLocation_h

#include "WalkContext.h"

#include <cstdint>
#include <vector>

namespace meray
{
namespace detail
{

// The cells containing the eye (the view frame's origin of `ctx`'s perspective view points),
// exact tests, boundary included; grouped into face-connected parts separated by -1 (each part
// gets its walk); empty when the eye is outside the mesh.
std::vector<std::int64_t> LocateEye(const Context& ctx, int threads);

} // namespace detail
} // namespace meray

#endif

/**
 * @file AvailableMemory.h
 * @brief How much more memory this process can take before the system (or its container)
 * runs out: what decides whether ME's records are worth their bytes.
 */
#ifndef meray_AvailableMemory_h
#define meray_AvailableMemory_h

#include <cstdint>

namespace meray
{

/// Bytes the process may still allocate without swapping or being killed: the kernel's
/// MemAvailable, or less where a control group's memory limit is nearer. -1 where neither is
/// known (not Linux, no /proc).
std::int64_t AvailableMemoryBytes();

} // namespace meray

#endif

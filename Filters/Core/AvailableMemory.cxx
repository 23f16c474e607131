#include "AvailableMemory.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

namespace meray
{
namespace
{

// The first number in `path` (a control group's "max" reads as none), or -1.
std::int64_t ReadBytes(const char* path)
{
  std::ifstream in(path);
  std::int64_t value = -1;
  if (!(in >> value))
  {
    return -1;
  }
  return value;
}

std::int64_t KernelAvailable()
{
  std::ifstream in("/proc/meminfo");
  std::string line;
  while (std::getline(in, line))
  {
    if (line.compare(0, 13, "MemAvailable:") == 0)
    {
      std::istringstream fields(line.substr(13));
      std::int64_t kib = -1;
      return fields >> kib ? kib * 1024 : -1;
    }
  }
  return -1;
}

// A container's limit less its usage, cgroup v2 or v1; -1 without a limit. A v1 group without
// a limit reports a number near 2^63, which the minimum below ignores.
std::int64_t GroupAvailable()
{
  const std::int64_t limits[2] = { ReadBytes("/sys/fs/cgroup/memory.max"),
    ReadBytes("/sys/fs/cgroup/memory/memory.limit_in_bytes") };
  const std::int64_t usages[2] = { ReadBytes("/sys/fs/cgroup/memory.current"),
    ReadBytes("/sys/fs/cgroup/memory/memory.usage_in_bytes") };
  std::int64_t available = -1;
  for (int k = 0; k < 2; ++k)
  {
    if (limits[k] > 0 && usages[k] >= 0)
    {
      const std::int64_t left = std::max<std::int64_t>(limits[k] - usages[k], 0);
      available = available < 0 ? left : std::min(available, left);
    }
  }
  return available;
}

} // namespace

std::int64_t AvailableMemoryBytes()
{
  const std::int64_t kernel = KernelAvailable();
  const std::int64_t group = GroupAvailable();
  if (kernel < 0 || group < 0)
  {
    return std::max(kernel, group);
  }
  return std::min(kernel, group);
}

} // namespace meray

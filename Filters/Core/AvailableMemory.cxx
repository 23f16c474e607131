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
std::int64_t ReadBytes(const std::string& path)
{
  std::ifstream in(path);
  std::int64_t value = -1;
  return in >> value ? value : -1;
}

// The value of `key` in a "key value" file (/proc/meminfo, a group's memory.stat), or -1.
std::int64_t ReadField(const std::string& path, const std::string& key)
{
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
  {
    if (line.size() > key.size() && line.compare(0, key.size(), key) == 0 &&
      (line[key.size()] == ' ' || line[key.size()] == ':'))
    {
      std::istringstream fields(line.substr(key.size() + 1));
      std::int64_t value = -1;
      return fields >> value ? value : -1;
    }
  }
  return -1;
}

// This process' group in the v2 hierarchy ("0::/path") or the v1 memory controller's
// ("N:memory:/path"), or "" (then the mount's root: a group namespace shows "/" anyway).
std::string GroupPath(bool v2)
{
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  while (std::getline(in, line))
  {
    const std::size_t first = line.find(':'), second = line.find(':', first + 1);
    if (first == std::string::npos || second == std::string::npos)
    {
      continue;
    }
    const std::string controllers = line.substr(first + 1, second - first - 1);
    if (v2 ? line.compare(0, first, "0") == 0 && controllers.empty() : controllers == "memory")
    {
      return line.substr(second + 1);
    }
  }
  return "";
}

// What a group may still take: its limit less its usage, the page cache it could drop (its
// inactive files) not counted as used. -1 without a limit.
std::int64_t Left(std::int64_t limit, std::int64_t usage, std::int64_t inactiveFiles)
{
  if (limit <= 0 || usage < 0)
  {
    return -1;
  }
  return std::max<std::int64_t>(
    limit - std::max<std::int64_t>(usage - std::max<std::int64_t>(inactiveFiles, 0), 0), 0);
}

std::int64_t Nearer(std::int64_t a, std::int64_t b)
{
  return a < 0 ? b : b < 0 ? a : std::min(a, b);
}

// cgroup v2: the least left over the process' group and its ancestors.
std::int64_t GroupV2Available()
{
  std::string path = GroupPath(true);
  std::int64_t available = -1;
  for (;;)
  {
    const std::string dir = "/sys/fs/cgroup" + path;
    available = Nearer(available,
      Left(ReadBytes(dir + "/memory.max"), ReadBytes(dir + "/memory.current"),
        ReadField(dir + "/memory.stat", "inactive_file")));
    const std::size_t slash = path.find_last_of('/');
    if (path.empty() || slash == std::string::npos)
    {
      return available;
    }
    path.erase(slash);
  }
}

// cgroup v1: the group's hierarchical limit covers its ancestors'. A group without a limit
// reports a number near 2^63, which the minimum with the kernel's figure ignores.
std::int64_t GroupV1Available()
{
  std::string dir = "/sys/fs/cgroup/memory" + GroupPath(false);
  if (ReadBytes(dir + "/memory.usage_in_bytes") < 0)
  {
    dir = "/sys/fs/cgroup/memory"; // the group is not visible here: the mount's root
  }
  const std::string stat = dir + "/memory.stat";
  return Left(ReadField(stat, "hierarchical_memory_limit"),
    ReadBytes(dir + "/memory.usage_in_bytes"), ReadField(stat, "total_inactive_file"));
}

} // namespace

std::int64_t AvailableMemoryBytes()
{
  const std::int64_t kib = ReadField("/proc/meminfo", "MemAvailable");
  const std::int64_t kernel = kib < 0 ? -1 : kib * 1024;
  return Nearer(kernel, Nearer(GroupV2Available(), GroupV1Available()));
}

} // namespace meray

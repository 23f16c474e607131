#include "Fingerprint.h"

#include "Parallel.h"

#include <cstring>
#include <vector>

namespace meray
{

namespace
{
constexpr std::uint64_t Step = 0x9E3779B97F4A7C15ull; // 2^64 / golden ratio: odd, well mixed

// SplitMix64's finaliser: every input bit moves every output bit, so that edits of several
// words do not cancel in the sum (with w xor key alone, two sign flips of doubles, bit 63 of
// two words, added 2 * 2^63 = 0: a mirrored mesh looked unchanged).
inline std::uint64_t Mix(std::uint64_t z)
{
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint64_t SumWords(const unsigned char* bytes, std::int64_t begin, std::int64_t end)
{
  std::uint64_t sum = 0;
  std::uint64_t key = static_cast<std::uint64_t>(begin) * Step;
  for (std::int64_t i = begin; i < end; ++i)
  {
    std::uint64_t word;
    std::memcpy(&word, bytes + 8 * i, sizeof(word));
    sum += Mix(word ^ key);
    key += Step;
  }
  return sum;
}
} // namespace

std::uint64_t Fingerprint(const void* data, std::size_t bytes, int threads)
{
  if (!data || bytes == 0)
  {
    return 0;
  }
  const auto* p = static_cast<const unsigned char*>(data);
  const auto words = static_cast<std::int64_t>(bytes / 8);
  // Below a few MB a thread costs more to start than it saves.
  const int used = words < (std::int64_t(1) << 19) ? 1 : ResolveThreadCount(threads);
  std::vector<std::uint64_t> parts(used, 0);
  ParallelForBlocks(words, used,
    [&](std::int64_t begin, std::int64_t end, int t) { parts[t] = SumWords(p, begin, end); });
  std::uint64_t sum = 0;
  for (std::uint64_t part : parts)
  {
    sum += part;
  }
  std::uint64_t tail = 0;
  std::memcpy(&tail, p + 8 * words, bytes % 8);
  return sum + Mix(tail ^ (static_cast<std::uint64_t>(words) * Step)) + bytes;
}

} // namespace meray

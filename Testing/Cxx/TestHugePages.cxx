// HugePageAllocator: the arrays it holds behave as std::vector's (contents, copies, growth),
// the large ones start on a 2 MiB boundary with the huge-page advice set, and freeing them
// returns all their address space (the mapping's slack included); it default-initialises what
// it constructs.
#include "HugePages.h"
#include "TestHelpers.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <new>
#include <sstream>
#include <string>
#include <utility>

using namespace meray;
using namespace meraytest;

namespace
{

constexpr std::size_t MiB = std::size_t(1) << 20;

bool Aligned(const void* p, std::size_t alignment)
{
  return reinterpret_cast<std::uintptr_t>(p) % alignment == 0;
}

#if defined(__linux__)
// The VmFlags line of the mapping of /proc/self/smaps that holds `p` ("" if none does).
std::string FlagsOfMapping(const void* p)
{
  const auto address = reinterpret_cast<std::uintptr_t>(p);
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line))
  {
    std::uintptr_t begin = 0, end = 0;
    char dash = 0;
    std::istringstream header(line);
    if (header >> std::hex >> begin >> dash >> end && dash == '-')
    {
      inside = begin <= address && address < end;
      continue;
    }
    if (inside && line.compare(0, 8, "VmFlags:") == 0)
    {
      return line;
    }
  }
  return "";
}

// The process's address space in kB (VmSize of /proc/self/status).
long AddressSpaceKB()
{
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
  {
    if (line.compare(0, 7, "VmSize:") == 0)
    {
      return std::stol(line.substr(7));
    }
  }
  return -1;
}
#endif

void test01_small_arrays_are_ordinary_vectors()
{
  HugePageVector<double> v(1000, 2.5);
  MERAY_CHECK(Aligned(v.data(), alignof(double)));
  double sum = 0.0;
  for (double x : v)
  {
    sum += x;
  }
  MERAY_CHECK(sum == 2500.0);
  v.push_back(1.0);
  MERAY_CHECK(v.size() == 1001 && v.back() == 1.0);
}

void test02_large_arrays_start_on_a_huge_page_with_the_advice()
{
  // 3 MiB and a bit: one huge page, and a tail that is not one.
  const std::size_t n = (3 * MiB + 1000) / sizeof(double);
  HugePageVector<double> v(n);
  MERAY_CHECK(Aligned(v.data(), 2 * MiB));
  bool zero = true;
  for (double x : v)
  {
    zero = zero && x == 0.0;
  }
  MERAY_CHECK(zero); // fresh pages, which nothing wrote (the elements are default-initialised)
  for (std::size_t i = 0; i < n; ++i)
  {
    v[i] = static_cast<double>(i);
  }
  MERAY_CHECK(v[n - 1] == static_cast<double>(n - 1) && v[n / 2] == static_cast<double>(n / 2));
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  const std::string flags = FlagsOfMapping(v.data());
  MERAY_CHECK(!flags.empty());
  MERAY_CHECK(flags.find(" hg") != std::string::npos); // MADV_HUGEPAGE set on the mapping
#endif
}

void test03_copies_growth_and_swaps_keep_the_contents()
{
  HugePageVector<std::int32_t> a;
  for (std::int32_t i = 0; i < 2000000; ++i) // grows from small storage into mapped storage
  {
    a.push_back(i ^ 0x5a5a);
  }
  HugePageVector<std::int32_t> b = a;
  MERAY_CHECK(b.size() == a.size() && b == a);
  HugePageVector<std::int32_t> c = std::move(b);
  MERAY_CHECK(c == a && b.empty());
  c.resize(100); // back below a huge page
  c.shrink_to_fit();
  MERAY_CHECK(c.size() == 100 && c[99] == (99 ^ 0x5a5a));
  HugePageVector<std::int32_t>().swap(a);
  MERAY_CHECK(a.empty() && a.capacity() == 0);
}

void test04_freed_arrays_return_their_address_space()
{
#if defined(__linux__)
  const long before = AddressSpaceKB();
  MERAY_CHECK(before > 0);
  for (int k = 0; k < 64; ++k)
  {
    HugePageVector<std::uint8_t> v(64 * MiB + 4097 * static_cast<std::size_t>(k));
    v[v.size() - 1] = 1;
  }
  // 64 arrays of 64 MiB: a leaked slack or array would show as >= 2 MiB each.
  MERAY_CHECK(AddressSpaceKB() - before < 8 * 1024);
#endif
}

void test05_impossible_sizes_throw_bad_alloc()
{
  HugePageAllocator<double> allocator;
  bool threw = false;
  try
  {
    allocator.allocate(SIZE_MAX / sizeof(double));
  }
  catch (const std::bad_alloc&)
  {
    threw = true;
  }
  MERAY_CHECK(threw);
}

// Both allocators construct an element by default-initialising it: the bytes already there stay
// (a value-initialising construct, std::allocator's, would zero them: a serial fill of every
// array sized).
template <typename Allocator>
bool DefaultInitialises()
{
  Allocator allocator;
  alignas(std::int64_t) unsigned char raw[sizeof(std::int64_t)];
  std::memset(raw, 0x5a, sizeof raw);
  auto* p = reinterpret_cast<std::int64_t*>(raw);
  std::allocator_traits<Allocator>::construct(allocator, p);
  bool kept = true;
  for (unsigned char byte : raw)
  {
    kept = kept && byte == 0x5a;
  }
  std::allocator_traits<Allocator>::construct(allocator, p, std::int64_t(7));
  return kept && *p == 7;
}

void test06_construct_default_initialises()
{
  MERAY_CHECK(DefaultInitialises<HugePageAllocator<std::int64_t>>());
}
}

int main()
{
  test01_small_arrays_are_ordinary_vectors();
  test02_large_arrays_start_on_a_huge_page_with_the_advice();
  test03_copies_growth_and_swaps_keep_the_contents();
  test04_freed_arrays_return_their_address_space();
  test05_impossible_sizes_throw_bad_alloc();
  test06_construct_default_initialises();
  return Finish("TestHugePages");
}

#ifndef meray_HugePages_h
#define meray_HugePages_h

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace meray
{

// The construct() of an allocator whose vectors default-initialise their new elements
// (std::vector value-initialises through std::allocator: a zero-fill of plain values).
struct DefaultInitialising
{
  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible<U>::value)
  {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args)
  {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

// An allocator for the large arrays read or written at random: those of a walk step (view
// points, packed neighbours, ME's records) and those of the topology build (use-sets, their
// per-thread cursors, the unpacked neighbours). From 2 MiB up, the storage is 2 MiB aligned
// and asked for transparent huge pages before the vector's initialisation first touches it.
// In a mesh of millions of cells such accesses land on pages far apart, and with 4 KiB pages
// each one costs a TLB miss (and the build a page fault every 4 KiB); Debian's kernels give
// huge pages only where madvise asks (transparent_hugepage=madvise). Elsewhere, and where the
// kernel declines, the pages stay small.
//
// Elements are default-initialised (DefaultInitialising), so that sizing an array writes
// nothing: its first writer (a parallel loop, or the one thread that owns the array) touches
// its pages, instead of a serial zero-fill that also waits for the kernel's huge pages one by
// one.
template <typename T>
struct HugePageAllocator : DefaultInitialising
{
  using value_type = T;
  static constexpr std::size_t HugePage = std::size_t(2) << 20;

  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&)
  {
  }

  T* allocate(std::size_t n)
  {
    if (n > (SIZE_MAX - 2 * HugePage) / sizeof(T))
    {
      throw std::bad_alloc();
    }
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const std::size_t bytes = Mapped(n);
    if (bytes >= HugePage)
    {
      // Mapped with a huge page's slack, then trimmed to an aligned start and the array's own
      // length: no more memory than the array's, and its tail (short of a huge page) stays in
      // small pages.
      void* raw =
        mmap(nullptr, bytes + HugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (raw == MAP_FAILED)
      {
        throw std::bad_alloc();
      }
      const auto begin = reinterpret_cast<std::uintptr_t>(raw);
      const std::uintptr_t aligned = (begin + HugePage - 1) & ~(HugePage - 1);
      if (aligned > begin)
      {
        munmap(raw, aligned - begin);
      }
      const std::uintptr_t end = begin + bytes + HugePage;
      if (end > aligned + bytes)
      {
        munmap(reinterpret_cast<void*>(aligned + bytes), end - aligned - bytes);
      }
      madvise(reinterpret_cast<void*>(aligned), bytes, MADV_HUGEPAGE); // refused: small pages
      return reinterpret_cast<T*>(aligned);
    }
#endif
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(alignof(T))));
  }

  void deallocate(T* p, std::size_t n)
  {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (Mapped(n) >= HugePage)
    {
      munmap(p, Mapped(n));
      return;
    }
#endif
    ::operator delete(p, std::align_val_t(alignof(T)));
  }

  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const
  {
    return true;
  }
  template <typename U>
  bool operator!=(const HugePageAllocator<U>&) const
  {
    return false;
  }

private:
  static constexpr std::size_t SmallPage = 4096;
  static std::size_t Mapped(std::size_t n)
  {
    return (n * sizeof(T) + SmallPage - 1) & ~(SmallPage - 1);
  }
};

template <typename T>
using HugePageVector = std::vector<T, HugePageAllocator<T>>;

} // namespace meray

#endif

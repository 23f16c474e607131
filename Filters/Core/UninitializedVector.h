/**
 * @file UninitializedVector.h
 * @brief A std::vector whose resize() leaves new elements uninitialised, for large arrays that a
 * parallel loop fills anyway: sizing them costs no serial pass over the memory, and their pages
 * are first touched by the threads that fill them.
 */
#ifndef meray_UninitializedVector_h
#define meray_UninitializedVector_h

#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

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

template <typename T>
struct UninitializedAllocator
  : std::allocator<T>
  , DefaultInitialising
{
  static_assert(std::is_trivially_default_constructible<T>::value, "only for plain values");
  template <typename U>
  struct rebind
  {
    using other = UninitializedAllocator<U>;
  };
  UninitializedAllocator() = default;
  template <typename U>
  UninitializedAllocator(const UninitializedAllocator<U>&) noexcept
  {
  }
  // Not std::allocator's (C++17 still has one): it value-initialises.
  using DefaultInitialising::construct;
};

template <typename T>
using UninitializedVector = std::vector<T, UninitializedAllocator<T>>;

} // namespace meray

#endif

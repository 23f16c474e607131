/**
 * @file Fingerprint.h
 * @brief A 64-bit fingerprint of a block of memory, to tell an array edited in place from one
 * left alone when nothing else says so.
 *
 * The renderer reads its caller's arrays in place and keeps what it derived from them (the
 * topology from the connectivity, the checks of the points and scalars). An edit that tells
 * no one (VTK 9.1's vtkCellArray::ReplaceCellAtId, SetValue on an array, a write through a
 * NumPy view) would leave those stale, and stale point ids read out of bounds. The fingerprint
 * is the sum over the 8-byte words w_i of mix(w_i xor (i * K)), mix a 64-bit finaliser: any one
 * changed word changes it, and several only by a 2^-64 chance. Its cost per frame is measured
 * by scripts/input_check_cost.py (docs/robustness.md quotes it).
 */
#ifndef meray_Fingerprint_h
#define meray_Fingerprint_h

#include <cstddef>
#include <cstdint>

namespace meray
{

/// The fingerprint of the `bytes` bytes at `data` (null or 0 bytes: 0), on `threads` threads.
std::uint64_t Fingerprint(const void* data, std::size_t bytes, int threads);

/// What a reader holds of an array: where it is, its size and its fingerprint.
struct ArrayFingerprint
{
  const void* Data = nullptr;
  std::size_t Bytes = 0;
  std::uint64_t Sum = 0;

  static ArrayFingerprint Of(const void* data, std::size_t bytes, int threads)
  {
    return { data, bytes, Fingerprint(data, bytes, threads) };
  }
  /// Whether the `bytes` at `data`, anywhere, hold what this memory held (a new array with
  /// the same values).
  bool SameValues(const void* data, std::size_t bytes, int threads) const
  {
    return bytes == this->Bytes && Fingerprint(data, bytes, threads) == this->Sum;
  }
  /// Whether `data` is the same memory, of the same size, holding what it held.
  bool Matches(const void* data, std::size_t bytes, int threads) const
  {
    return data == this->Data && bytes == this->Bytes &&
      Fingerprint(data, bytes, threads) == this->Sum;
  }
};

} // namespace meray

#endif

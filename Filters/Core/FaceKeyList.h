/**
 * @file FaceKeyList.h
 * @brief Lists of boundary face keys: 32-bit where every key fits, 64-bit otherwise, so that
 * the keys are only wide where a mesh needs them (past 134,217,727 cells at 16 slots).
 */
#ifndef meray_FaceKeyList_h
#define meray_FaceKeyList_h

#include "CellShapes.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace meray
{

class FaceKeyList
{
public:
  FaceKeyList() = default;
  explicit FaceKeyList(const std::vector<FaceKey>& keys) { this->Join({ &keys }); }

  /// The keys of per-thread lists, in order (each thread's block of cells after the last).
  void Join(const std::vector<std::vector<FaceKey>>& lists)
  {
    std::vector<const std::vector<FaceKey>*> parts;
    for (const auto& list : lists)
    {
      parts.push_back(&list);
    }
    this->Join(parts);
  }

  /// The keys of `parts`, in order, in the narrowest width that holds them all.
  void Join(const std::vector<const std::vector<FaceKey>*>& parts)
  {
    this->Clear();
    std::size_t size = 0;
    FaceKey largest = 0;
    for (const auto* part : parts)
    {
      size += part->size();
      for (FaceKey key : *part)
      {
        largest = std::max(largest, key);
      }
    }
    this->Wide = largest > std::numeric_limits<std::int32_t>::max();
    if (this->Wide)
    {
      this->WideKeys.reserve(size);
    }
    else
    {
      this->NarrowKeys.reserve(size);
    }
    for (const auto* part : parts)
    {
      for (FaceKey key : *part)
      {
        if (this->Wide)
        {
          this->WideKeys.push_back(key);
        }
        else
        {
          this->NarrowKeys.push_back(static_cast<std::int32_t>(key));
        }
      }
    }
  }

  void Clear()
  {
    std::vector<std::int32_t>().swap(this->NarrowKeys);
    std::vector<FaceKey>().swap(this->WideKeys);
    this->Wide = false;
  }

  std::size_t size() const { return this->Wide ? this->WideKeys.size() : this->NarrowKeys.size(); }
  bool empty() const { return this->size() == 0; }
  FaceKey operator[](std::size_t k) const
  {
    return this->Wide ? this->WideKeys[k] : static_cast<FaceKey>(this->NarrowKeys[k]);
  }
  std::size_t Bytes() const
  {
    return this->NarrowKeys.capacity() * sizeof(std::int32_t) +
      this->WideKeys.capacity() * sizeof(FaceKey);
  }
  bool IsWide() const { return this->Wide; }

  class Iterator
  {
  public:
    Iterator(const FaceKeyList* list, std::size_t k)
      : List(list)
      , K(k)
    {
    }
    FaceKey operator*() const { return (*this->List)[this->K]; }
    Iterator& operator++()
    {
      ++this->K;
      return *this;
    }
    bool operator!=(const Iterator& other) const { return this->K != other.K; }

  private:
    const FaceKeyList* List;
    std::size_t K;
  };
  Iterator begin() const { return Iterator(this, 0); }
  Iterator end() const { return Iterator(this, this->size()); }

  bool operator==(const FaceKeyList& other) const
  {
    if (this->size() != other.size())
    {
      return false;
    }
    for (std::size_t k = 0; k < this->size(); ++k)
    {
      if ((*this)[k] != other[k])
      {
        return false;
      }
    }
    return true;
  }
  bool operator!=(const FaceKeyList& other) const { return !(*this == other); }

private:
  bool Wide = false;
  std::vector<std::int32_t> NarrowKeys;
  std::vector<FaceKey> WideKeys;
};

} // namespace meray

#endif

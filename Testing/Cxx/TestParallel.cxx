// The core's fork-join (Parallel.h): every block runs once on its own thread, and an exception
// thrown in any block, on a worker or on the calling thread, reaches the caller once every
// thread has finished (an exception escaping a std::thread ends the process); collected values
// keep their items' order.
#include "Parallel.h"
#include "TestHelpers.h"

#include <atomic>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

using namespace meray;
using namespace meraytest;

namespace
{

void test01_blocks_cover_the_range_once()
{
  std::vector<std::atomic<int>> hits(1000);
  ParallelForBlocks(1000, 4,
    [&](std::int64_t begin, std::int64_t end, int)
    {
      for (std::int64_t i = begin; i < end; ++i)
      {
        ++hits[i];
      }
    });
  int wrong = 0;
  for (auto& h : hits)
  {
    wrong += h != 1 ? 1 : 0;
  }
  MERAY_CHECK(wrong == 0);
}

// Block `thrower` throws std::bad_alloc; the others count themselves done.
bool ThrowsThroughTheCaller(int thrower)
{
  std::atomic<int> finished(0);
  try
  {
    ParallelForBlocks(4, 4,
      [&](std::int64_t, std::int64_t, int thread)
      {
        if (thread == thrower)
        {
          throw std::bad_alloc();
        }
        ++finished;
      });
  }
  catch (const std::bad_alloc&)
  {
    return finished == 3; // the other blocks ran to their end before the rethrow
  }
  return false;
}

void test02_a_worker_exception_reaches_the_caller()
{
  MERAY_CHECK(ThrowsThroughTheCaller(2));
}

void test03_the_calling_threads_exception_waits_for_the_workers()
{
  MERAY_CHECK(ThrowsThroughTheCaller(0));
}

void test04_dynamic_items_rethrow_too()
{
  bool caught = false;
  try
  {
    ParallelForDynamic(100, 3,
      [](std::int64_t item, int)
      {
        if (item == 57)
        {
          throw std::runtime_error("item 57");
        }
      });
  }
  catch (const std::runtime_error& e)
  {
    caught = std::string(e.what()) == "item 57";
  }
  MERAY_CHECK(caught);
}

// ParallelCollect keeps the values of the items kept, in the items' order, whatever the
// threads (the missing-ray count's grid relies on increasing indices).
void test05_collect_keeps_the_order()
{
  for (std::int64_t n : { 0, 1, 7, 1000 })
  {
    for (int threads : { 1, 2, 3, 16 })
    {
      const std::vector<std::int64_t> kept = ParallelCollect<std::int64_t>(n, threads,
        [](std::int64_t k, std::int64_t& value)
        {
          value = 10 * k;
          return k % 3 != 1;
        });
      std::vector<std::int64_t> expected;
      for (std::int64_t k = 0; k < n; ++k)
      {
        if (k % 3 != 1)
        {
          expected.push_back(10 * k);
        }
      }
      MERAY_CHECK(kept == expected);
    }
  }
}
}

int main()
{
  test01_blocks_cover_the_range_once();
  test02_a_worker_exception_reaches_the_caller();
  test03_the_calling_threads_exception_waits_for_the_workers();
  test04_dynamic_items_rethrow_too();
  test05_collect_keeps_the_order();
  return Finish("TestParallel");
}

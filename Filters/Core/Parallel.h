/**
 * @file Parallel.h
 * @brief Minimal fork-join helpers on std::thread (the core must not depend on VTK's SMP).
 */
#ifndef meray_Parallel_h
#define meray_Parallel_h

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <thread>
#include <vector>

namespace meray
{

/// Number of worker threads to use for a request of `requested` (0 = all hardware threads).
inline int ResolveThreadCount(int requested)
{
  if (requested > 0)
  {
    return requested;
  }
  const unsigned hardware = std::thread::hardware_concurrency();
  return hardware == 0 ? 1 : static_cast<int>(hardware);
}

/// Calls body(begin, end, thread) on `threads` contiguous blocks of [0, n). An exception in any
/// block (std::bad_alloc, say) is rethrown to the caller once every thread has finished: one
/// escaping a worker would end the process (std::terminate).
template <typename Body>
void ParallelForBlocks(std::int64_t n, int threads, Body&& body)
{
  threads = static_cast<int>(std::max<std::int64_t>(1, std::min<std::int64_t>(threads, n)));
  if (threads <= 1)
  {
    body(std::int64_t(0), n, 0);
    return;
  }
  std::vector<std::exception_ptr> failures(threads);
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  bool started = true;
  for (int t = 1; t < threads && started; ++t)
  {
    try
    {
      pool.emplace_back(
        [&, t]
        {
          try
          {
            body(n * t / threads, n * (t + 1) / threads, t);
          }
          catch (...)
          {
            failures[t] = std::current_exception();
          }
        });
    }
    catch (...)
    {
      // No thread to be had (std::system_error): the blocks from t on are not done, which
      // the rethrow below reports; the threads already running are joined first.
      failures[t] = std::current_exception();
      started = false;
    }
  }
  if (started)
  {
    try
    {
      body(std::int64_t(0), n / threads, 0);
    }
    catch (...)
    {
      failures[0] = std::current_exception();
    }
  }
  for (auto& worker : pool)
  {
    worker.join();
  }
  for (const std::exception_ptr& failure : failures)
  {
    if (failure)
    {
      std::rethrow_exception(failure);
    }
  }
}

/// The values make(k, value) produced for k in [0, n) (those for which it returned true), in
/// the order of k: each thread fills its own list over its block, and the lists are joined.
template <typename T, typename Make>
std::vector<T> ParallelCollect(std::int64_t n, int threads, Make&& make)
{
  std::vector<std::vector<T>> parts(std::max(1, threads));
  ParallelForBlocks(n, threads,
    [&](std::int64_t begin, std::int64_t end, int thread)
    {
      std::vector<T>& mine = parts[thread];
      for (std::int64_t k = begin; k < end; ++k)
      {
        T value;
        if (make(k, value))
        {
          mine.push_back(value);
        }
      }
    });
  std::size_t total = 0;
  for (const std::vector<T>& part : parts)
  {
    total += part.size();
  }
  std::vector<T> all;
  all.reserve(total);
  for (std::vector<T>& part : parts)
  {
    all.insert(all.end(), part.begin(), part.end());
    part = std::vector<T>();
  }
  return all;
}

/// Calls body(item, thread) for items 0..n-1 handed out dynamically (for uneven work).
template <typename Body>
void ParallelForDynamic(std::int64_t n, int threads, Body&& body)
{
  std::atomic<std::int64_t> next(0);
  ParallelForBlocks(threads, threads,
    [&](std::int64_t, std::int64_t, int thread)
    {
      for (std::int64_t item = next++; item < n; item = next++)
      {
        body(item, thread);
      }
    });
}

} // namespace meray

#endif

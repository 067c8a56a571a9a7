// A minimal parallel loop for the simulation runs of one evaluation or one comparison, and a runner of
// unlike tasks on top of it: no pool to keep, threads are cheap next to runs of milliseconds.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <system_error>
#include <thread>
#include <vector>

namespace quadtune {

/// Calls task(0) … task(count − 1), each once, on up to `threads` threads (the calling one included),
/// handing out the indices in increasing order. When the system cannot start a thread, the threads that
/// did start (at least the calling one) share the work. `task` must not throw.
template <class Task>
void ForEachInParallel(std::size_t count, int threads, const Task& task) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < count; i = next++) task(i);
  };
  const int extra = std::clamp(threads, 1, static_cast<int>(std::max<std::size_t>(count, 1))) - 1;
  std::vector<std::thread> pool;
  try {
    pool.reserve(static_cast<std::size_t>(extra));
    for (int t = 0; t < extra; ++t) pool.emplace_back(worker);
  } catch (const std::system_error&) {  // fewer threads than asked
  }
  worker();
  for (std::thread& t : pool) t.join();
}

/// Runs tasks[0..n) on `threads` threads, each task exactly once (ForEachInParallel); rethrows the first
/// failure in task order, after every task has run.
inline void RunTasks(const std::vector<std::function<void()>>& tasks, int threads) {
  std::vector<std::exception_ptr> failures(tasks.size());
  ForEachInParallel(tasks.size(), threads, [&](std::size_t i) {
    try {
      tasks[i]();
    } catch (...) {
      failures[i] = std::current_exception();
    }
  });
  for (const std::exception_ptr& f : failures) {
    if (f) std::rethrow_exception(f);
  }
}

}  // namespace quadtune

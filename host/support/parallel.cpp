#include "host/support/parallel.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <thread>
#include <vector>

namespace sss {

int worker_count() {
  if (const char* env = std::getenv("SSS_THREADS")) {
    const int n = std::atoi(env);
    if (n > 0) return n;
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)), total_(std::max<std::size_t>(total, 1)), start_(std::chrono::steady_clock::now()),
      terminal_(isatty(STDERR_FILENO) != 0) {}

Progress::~Progress() {
  if (printed_ && last_decile_ < 10) std::fprintf(stderr, "%s%s: 100%%\n", terminal_ ? "\r" : "", label_.c_str());
}

void Progress::advance(std::size_t done) {
  const std::size_t now_done = done_ += done;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (elapsed < 1.0) return;
  std::lock_guard<std::mutex> lock(print_mutex_);
  const int percent = static_cast<int>(100.0 * now_done / total_);
  if (terminal_) {
    if (elapsed - last_print_s_ < 0.5) return;
    last_decile_ = percent / 10;
    std::fprintf(stderr, "\r%s: %3d%%", label_.c_str(), percent);
  } else {
    if (percent / 10 == last_decile_) return;
    last_decile_ = percent / 10;
    std::fprintf(stderr, "%s: %d%%\n", label_.c_str(), percent);
  }
  std::fflush(stderr);
  last_print_s_ = elapsed;
  printed_ = true;
}

void parallel_for(std::size_t count, std::size_t grain, const std::function<void(std::size_t, std::size_t)>& body,
                  Progress* progress) {
  grain = std::max<std::size_t>(grain, 1);
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    for (;;) {
      const std::size_t begin = next.fetch_add(grain);
      if (begin >= count) return;
      const std::size_t end = std::min(count, begin + grain);
      try {
        body(begin, end);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = count;
        return;
      }
      if (progress) progress->advance(end - begin);
    }
  };
  const int threads = static_cast<int>(std::min<std::size_t>(worker_count(), (count + grain - 1) / grain));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace sss

// Work sharing over the machine's cores, with a progress line for long loops.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace sss {

// Number of worker threads: SSS_THREADS if set, otherwise the hardware concurrency.
int worker_count();

// Progress of a long loop on stderr: silent for the first second, then updated at most twice a
// second (in place on a terminal, one line per 10 % otherwise), and a final line when done.
class Progress {
 public:
  Progress(std::string label, std::size_t total);
  ~Progress();
  void advance(std::size_t done);

 private:
  std::string label_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  std::chrono::steady_clock::time_point start_;
  std::mutex print_mutex_;
  double last_print_s_ = 0.0;
  int last_decile_ = -1;
  bool printed_ = false;
  bool terminal_;
};

// Calls body(begin, end) over [0, count) in chunks of `grain`, on worker_count() threads.
// Each index is visited exactly once; chunks are handed out dynamically. The first exception
// thrown by a body is re-thrown on the caller's thread after all workers stop.
void parallel_for(std::size_t count, std::size_t grain, const std::function<void(std::size_t, std::size_t)>& body,
                  Progress* progress = nullptr);

// A loop whose result is needed only later, run in chunks by the pool's threads in the time they
// would otherwise wait: while the caller runs the serial steps between its parallel_for calls, and
// while a call's last chunks finish. finish() runs the chunks left on every thread and returns
// when all are done, re-throwing the first exception a chunk threw; the destructor finishes too
// (and drops the exception). `body` is called as parallel_for calls it, each chunk once, on any
// thread. Loops posted while others run wait for their chunks behind theirs. Inside a
// parallel_for's body, or with one worker, the whole loop runs in finish().
class BackgroundLoop {
 public:
  // A loop in stages: a stage's chunks start once every chunk of the stage before it has returned.
  struct Stage {
    std::size_t count, grain;
    std::function<void(std::size_t, std::size_t)> body;
  };
  explicit BackgroundLoop(std::vector<Stage> stages);
  BackgroundLoop(std::size_t count, std::size_t grain, std::function<void(std::size_t, std::size_t)> body);
  ~BackgroundLoop();
  BackgroundLoop(const BackgroundLoop&) = delete;
  BackgroundLoop& operator=(const BackgroundLoop&) = delete;
  void finish();

  struct Chunks;  // the loop's state, shared with the pool's threads

 private:
  std::shared_ptr<Chunks> chunks_;
  bool posted_ = false, finished_ = false;
};

}  // namespace sss

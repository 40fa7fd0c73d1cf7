#include "host/support/parallel.h"

#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <cstdint>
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

// Hands out a background loop's chunks, numbered through its stages in order: a stage's chunks
// wait until every chunk of the one before has returned. `active` counts the threads between
// taking a chunk and returning from it, so that once `next` has passed the last chunk and `active`
// is 0 no body runs or will run (a thread counts itself active before it takes a chunk).
struct BackgroundLoop::Chunks {
  std::vector<Stage> stages;
  std::vector<std::size_t> first_chunk;                  // each stage's first chunk, then the total
  std::unique_ptr<std::atomic<std::size_t>[]> returned;  // each stage's chunks returned
  std::atomic<std::size_t> next{0};
  std::atomic<int> active{0};
  std::mutex failure_mutex;
  std::exception_ptr failure;

  explicit Chunks(std::vector<Stage> all) : stages(std::move(all)), returned(new std::atomic<std::size_t>[stages.size()]) {
    first_chunk.push_back(0);
    for (std::size_t s = 0; s < stages.size(); ++s) {
      stages[s].grain = std::max<std::size_t>(stages[s].grain, 1);
      first_chunk.push_back(first_chunk.back() + (stages[s].count + stages[s].grain - 1) / stages[s].grain);
      returned[s] = 0;
    }
  }
  std::size_t total() const { return first_chunk.back(); }
  std::size_t stage_of(std::size_t chunk) const {
    return static_cast<std::size_t>(std::upper_bound(first_chunk.begin(), first_chunk.end(), chunk) - first_chunk.begin()) - 1;
  }
  bool ready(std::size_t chunk) const {
    const std::size_t s = stage_of(chunk);
    for (std::size_t before = 0; before < s; ++before)  // not only the one before: it may be empty
      if (returned[before].load() != first_chunk[before + 1] - first_chunk[before]) return false;
    return true;
  }
  bool left() const {
    const std::size_t chunk = next.load();
    return chunk < total() && ready(chunk);
  }
  // Runs one chunk on this thread; false when none was left or ready.
  bool run_one() {
    ++active;
    std::size_t chunk = next.load();
    do {
      if (chunk >= total() || !ready(chunk)) {
        --active;
        return false;
      }
    } while (!next.compare_exchange_weak(chunk, chunk + 1));
    const std::size_t s = stage_of(chunk);
    const Stage& stage = stages[s];
    const std::size_t begin = (chunk - first_chunk[s]) * stage.grain;
    try {
      stage.body(begin, std::min(stage.count, begin + stage.grain));
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = total();
    }
    ++returned[s];
    --active;
    return true;
  }
  // Runs chunks until none is left to hand out, waiting where a stage waits for another thread's.
  void run_all() {
    while (next.load() < total())
      if (!run_one()) std::this_thread::yield();
  }
};

namespace {

// Threads kept from one parallel_for to the next. Pass 1 of a frame makes some 25 calls of a
// millisecond or less, with serial steps of a fraction of one between them; on this 2-core VM
// starting and joining threads cost 60-100 us a call, and waking a thread asleep on a condition
// variable about as much (measured: a kept pool that always slept gained nothing). So a worker
// that has finished a job spins for kSpin on the job counter before it sleeps, and a call that
// follows within that time starts at once.
class WorkerPool {
 public:
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(sleep_mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

  // Runs `job` on the caller and on `helpers` workers; returns when all of them have returned
  // (running background chunks while it waits for them).
  void run(int helpers, const std::function<void()>& job) {
    std::lock_guard<std::mutex> one_job(job_mutex_);
    start_workers(helpers);
    {
      // The job, its helper count and its generation together: a worker that was slow to see
      // the last job reads all three of the next one, never a mix.
      std::lock_guard<std::mutex> lock(publish_mutex_);
      job_ = &job;
      helpers_ = helpers;
      running_ = helpers;
      generation_.fetch_add(1);
    }
    if (sleepers_.load() > 0) {
      std::lock_guard<std::mutex> lock(sleep_mutex_);
      wake_.notify_all();
    }
    job();
    while (running_.load() > 0)
      if (!run_background_chunk()) std::this_thread::yield();
  }

  // The workers take up `chunks` whenever they have no job, after those of the loops posted before.
  void post_background(std::shared_ptr<BackgroundLoop::Chunks> chunks, int helpers) {
    {
      std::lock_guard<std::mutex> one_job(job_mutex_);
      start_workers(helpers);
    }
    {
      std::lock_guard<std::mutex> lock(sleep_mutex_);
      background_.push_back(std::move(chunks));
      has_background_ = true;
    }
    wake_.notify_all();
  }
  void remove_background(const BackgroundLoop::Chunks* chunks) {
    std::lock_guard<std::mutex> lock(sleep_mutex_);
    std::erase_if(background_, [&](const auto& posted) { return posted.get() == chunks; });
    has_background_ = !background_.empty();
  }

  // Set on the pool's threads and on a caller while its job runs: a parallel_for inside a job
  // runs on the thread that calls it (the pool is busy with the outer one).
  static thread_local bool in_job;

 private:
  static constexpr std::chrono::microseconds kSpin{500};

  // Called with job_mutex_ held.
  void start_workers(int helpers) {
    while (static_cast<int>(threads_.size()) < helpers) {
      const int index = static_cast<int>(threads_.size());
      threads_.emplace_back([this, index, seen = generation_.load()] { work(index, seen); });
    }
  }

  // With sleep_mutex_ held: the first posted loop with chunks left, or null.
  std::shared_ptr<BackgroundLoop::Chunks> background_with_chunks() const {
    for (const auto& chunks : background_)
      if (chunks->left()) return chunks;
    return nullptr;
  }

  bool run_background_chunk() {
    if (!has_background_.load()) return false;
    std::shared_ptr<BackgroundLoop::Chunks> chunks;
    {
      std::lock_guard<std::mutex> lock(sleep_mutex_);
      chunks = background_with_chunks();
    }
    return chunks && chunks->run_one();
  }

  void work(int index, std::uint64_t seen) {
    in_job = true;
    for (;;) {
      // Until the next job: background chunks, else a spin, else sleep.
      auto spin_until = std::chrono::steady_clock::now() + kSpin;
      while (generation_.load() == seen) {
        if (run_background_chunk()) {
          spin_until = std::chrono::steady_clock::now() + kSpin;
        } else if (std::chrono::steady_clock::now() < spin_until) {
          std::this_thread::yield();
        } else {
          std::unique_lock<std::mutex> lock(sleep_mutex_);
          ++sleepers_;
          wake_.wait(lock, [&] { return stopping_ || generation_.load() != seen || background_with_chunks(); });
          --sleepers_;
          if (stopping_) return;
          spin_until = std::chrono::steady_clock::now() + kSpin;
        }
      }
      const std::function<void()>* job;
      bool helping;
      {
        std::lock_guard<std::mutex> lock(publish_mutex_);
        seen = generation_.load();
        job = job_;
        helping = index < helpers_;
      }
      if (helping) {
        (*job)();
        running_.fetch_sub(1);
      }
    }
  }

  std::mutex job_mutex_, publish_mutex_, sleep_mutex_;
  std::condition_variable wake_;
  std::vector<std::thread> threads_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> sleepers_{0}, running_{0};
  std::vector<std::shared_ptr<BackgroundLoop::Chunks>> background_;  // guarded by sleep_mutex_
  std::atomic<bool> has_background_{false};
  const std::function<void()>* job_ = nullptr;
  int helpers_ = 0;
  bool stopping_ = false;
};

thread_local bool WorkerPool::in_job = false;

WorkerPool& worker_pool() {
  static WorkerPool pool;
  return pool;
}

}  // namespace

void parallel_for(std::size_t count, std::size_t grain, const std::function<void(std::size_t, std::size_t)>& body,
                  Progress* progress) {
  grain = std::max<std::size_t>(grain, 1);
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const std::function<void()> worker = [&] {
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
  if (threads <= 1 || WorkerPool::in_job) {
    worker();
  } else {
    WorkerPool::in_job = true;
    worker_pool().run(threads - 1, worker);
    WorkerPool::in_job = false;
  }
  if (failure) std::rethrow_exception(failure);
}

BackgroundLoop::BackgroundLoop(std::size_t count, std::size_t grain, std::function<void(std::size_t, std::size_t)> body)
    : BackgroundLoop(std::vector<Stage>{{count, grain, std::move(body)}}) {}

BackgroundLoop::BackgroundLoop(std::vector<Stage> stages) : chunks_(std::make_shared<Chunks>(std::move(stages))) {
  const int workers = worker_count();
  if (workers > 1 && !WorkerPool::in_job && chunks_->total() > 0) {
    worker_pool().post_background(chunks_, workers - 1);
    posted_ = true;
  }
}

BackgroundLoop::~BackgroundLoop() {
  try {
    finish();
  } catch (...) {
  }
}

void BackgroundLoop::finish() {
  if (finished_) return;
  finished_ = true;
  Chunks& chunks = *chunks_;
  if (posted_) {
    parallel_for(static_cast<std::size_t>(worker_count()), 1, [&](std::size_t, std::size_t) { chunks.run_all(); });
    while (chunks.active.load() > 0) std::this_thread::yield();
    worker_pool().remove_background(chunks_.get());
  } else {
    chunks.run_all();
  }
  if (chunks.failure) std::rethrow_exception(chunks.failure);
}

}  // namespace sss

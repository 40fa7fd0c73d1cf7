// parallel_for: every index once, whatever the thread count from one call to the next, inside
// another call's body, and after a body threw. BackgroundLoop: every index once while the caller
// runs parallel_for calls and serial work, its exception at finish(), two loops at once.
#include "host/support/parallel.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>
#include <vector>

namespace sss {
namespace {

// How many times parallel_for visited each index of [0, count).
std::vector<int> visits(std::size_t count, std::size_t grain) {
  std::vector<std::atomic<int>> seen(count);
  parallel_for(count, grain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) ++seen[i];
  });
  std::vector<int> out;
  for (const auto& s : seen) out.push_back(s.load());
  return out;
}

}  // namespace

TEST_CASE("parallel: every index once, from call to call and thread count to thread count", "[parallel]") {
  for (const char* threads : {"1", "2", "5", "2", "3"}) {
    setenv("SSS_THREADS", threads, 1);
    for (const std::size_t count : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{1000}})
      for (const std::size_t grain : {std::size_t{1}, std::size_t{3}, std::size_t{64}}) {
        const std::vector<int> seen = visits(count, grain);
        CHECK(seen == std::vector<int>(count, 1));
      }
  }
  unsetenv("SSS_THREADS");
}

TEST_CASE("parallel: a parallel_for inside a body visits every index once", "[parallel]") {
  setenv("SSS_THREADS", "3", 1);
  std::vector<std::atomic<int>> seen(40 * 25);
  parallel_for(40, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t outer = begin; outer < end; ++outer)
      parallel_for(25, 2, [&](std::size_t b, std::size_t e) {
        for (std::size_t inner = b; inner < e; ++inner) ++seen[outer * 25 + inner];
      });
  });
  unsetenv("SSS_THREADS");
  for (const auto& s : seen) CHECK(s.load() == 1);
}

TEST_CASE("parallel: a body's exception reaches the caller, and the next call visits every index", "[parallel]") {
  setenv("SSS_THREADS", "2", 1);
  CHECK_THROWS_AS(parallel_for(100, 1,
                               [](std::size_t begin, std::size_t) {
                                 if (begin == 57) throw std::runtime_error("body 57");
                               }),
                  std::runtime_error);
  const std::vector<int> seen = visits(500, 7);
  unsetenv("SSS_THREADS");
  CHECK(seen == std::vector<int>(500, 1));
}

TEST_CASE("parallel: a background loop visits every index once around the caller's own loops", "[parallel]") {
  for (const char* threads : {"1", "2", "3"}) {
    setenv("SSS_THREADS", threads, 1);
    for (const std::size_t grain : {std::size_t{1}, std::size_t{4}}) {
      std::vector<std::atomic<int>> seen(3000);
      BackgroundLoop loop(seen.size(), grain, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) ++seen[i];
      });
      // The caller's work meanwhile: loops of its own and serial steps between them.
      for (int round = 0; round < 20; ++round) {
        CHECK(visits(200, 3) == std::vector<int>(200, 1));
        volatile double serial = 0.0;
        for (int i = 0; i < 20000; ++i) serial = serial + 1.0 / (i + 1);
      }
      loop.finish();
      for (const auto& s : seen) CHECK(s.load() == 1);
    }
  }
  unsetenv("SSS_THREADS");
}

TEST_CASE("parallel: a background loop's stage starts after every chunk of the one before", "[parallel]") {
  for (const char* threads : {"1", "2", "3"}) {
    setenv("SSS_THREADS", threads, 1);
    std::vector<std::atomic<int>> first(600);
    std::atomic<int> early{0}, second{0};
    std::vector<BackgroundLoop::Stage> stages;
    // Each chunk of the first stage is slow, so that another thread would start the third while it
    // runs if the stages did not wait.
    stages.push_back({first.size(), 30, [&](std::size_t begin, std::size_t end) {
                        std::this_thread::sleep_for(std::chrono::microseconds(100));
                        for (std::size_t i = begin; i < end; ++i) ++first[i];
                      }});
    stages.push_back({0, 1, [](std::size_t, std::size_t) {}});  // an empty stage passes at once
    stages.push_back({200, 2, [&](std::size_t begin, std::size_t end) {
                        for (const auto& f : first)
                          if (f.load() != 1) ++early;
                        second += static_cast<int>(end - begin);
                      }});
    BackgroundLoop loop(std::move(stages));
    for (int round = 0; round < 10; ++round) CHECK(visits(300, 5) == std::vector<int>(300, 1));
    loop.finish();
    CHECK(early.load() == 0);
    CHECK(second.load() == 200);
  }
  unsetenv("SSS_THREADS");
}

TEST_CASE("parallel: a background loop's exception reaches finish(), and two loops run at once", "[parallel]") {
  setenv("SSS_THREADS", "2", 1);
  {
    BackgroundLoop failing(100, 1, [](std::size_t begin, std::size_t) {
      if (begin == 57) throw std::runtime_error("chunk 57");
    });
    std::vector<std::atomic<int>> second(300);
    BackgroundLoop other(second.size(), 2, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) ++second[i];
    });
    CHECK(visits(100, 1) == std::vector<int>(100, 1));
    other.finish();
    for (const auto& s : second) CHECK(s.load() == 1);
    CHECK_THROWS_AS(failing.finish(), std::runtime_error);
  }
  std::vector<std::atomic<int>> seen(500);
  BackgroundLoop next(seen.size(), 7, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) ++seen[i];
  });
  next.finish();
  const std::vector<int> after = visits(500, 7);
  unsetenv("SSS_THREADS");
  for (const auto& s : seen) CHECK(s.load() == 1);
  CHECK(after == std::vector<int>(500, 1));
}

TEST_CASE("parallel: a background loop inside a parallel_for body runs at its finish()", "[parallel]") {
  setenv("SSS_THREADS", "2", 1);
  std::vector<std::atomic<int>> seen(8 * 30);
  parallel_for(8, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t outer = begin; outer < end; ++outer) {
      BackgroundLoop inner(30, 4, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) ++seen[outer * 30 + i];
      });
      inner.finish();
    }
  });
  unsetenv("SSS_THREADS");
  for (const auto& s : seen) CHECK(s.load() == 1);
}

}  // namespace sss

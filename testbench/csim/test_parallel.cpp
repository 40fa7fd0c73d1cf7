// parallel_for: every index once, whatever the thread count from one call to the next, inside
// another call's body, and after a body threw.
#include "host/support/parallel.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <stdexcept>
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

}  // namespace sss

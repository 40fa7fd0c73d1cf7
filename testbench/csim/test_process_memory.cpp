// The per-row peak resident memory of `sss bench --table1` (host/support/process_memory.h):
// touching N bytes makes N bytes resident, so the peak rises by at least that; after a reset,
// with those bytes freed, the peak is the memory resident now, below the earlier peak.
#include "host/support/process_memory.h"

#include <catch2/catch.hpp>

#include <sys/mman.h>

#include <cstring>

TEST_CASE("the peak resident memory sees a touched allocation and forgets it after a reset", "[memory]") {
  constexpr std::size_t kBytes = std::size_t{256} << 20;
  const bool resettable = sss::reset_peak_resident_memory();
  const double before = sss::peak_resident_mib();
  REQUIRE(before > 0.0);
  {
    // mmap, not new: munmap gives the pages back at once (an allocator, or a sanitizer's
    // quarantine, may keep freed memory resident).
    void* block = mmap(nullptr, kBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    REQUIRE(block != MAP_FAILED);
    std::memset(block, 1, kBytes);  // resident only once written
    REQUIRE(sss::peak_resident_mib() >= before + 0.95 * (kBytes >> 20));
    munmap(block, kBytes);
  }
  const double with_block = sss::peak_resident_mib();
  if (!resettable) {
    WARN("skipped: this kernel does not let a process reset its VmHWM");
    return;
  }
  REQUIRE(sss::reset_peak_resident_memory());
  CHECK(sss::peak_resident_mib() < with_block - 0.5 * (kBytes >> 20));
}

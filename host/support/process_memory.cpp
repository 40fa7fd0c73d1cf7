#include "host/support/process_memory.h"

#include <malloc.h>

#include <fstream>
#include <string>

namespace sss {

void keep_freed_memory() {
  // 32 MiB is the largest block glibc lets its heap serve (HEAP_MAX_SIZE / 2 on 64-bit); larger
  // ones stay separate mappings, returned when freed.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

bool reset_peak_resident_memory() {
  malloc_trim(0);
  std::ofstream clear_refs("/proc/self/clear_refs");
  clear_refs << "5";
  clear_refs.flush();
  return static_cast<bool>(clear_refs);
}

double peak_resident_mib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // "VmHWM:  1234 kB"
  return 0.0;
}

}  // namespace sss

// The process's peak resident memory, measured per stretch of work: Linux keeps the peak
// (VmHWM in /proc/self/status) and lets a process reset it (writing 5 to /proc/self/clear_refs,
// Documentation/filesystems/proc.rst), so one process can report a peak for each row of a bench.
#pragma once

namespace sss {

// Resets the peak to the memory resident now. False where the kernel does not allow it (then
// peak_resident_mib is the peak since the process started).
bool reset_peak_resident_memory();

// The peak resident memory in MiB since the last reset (or the start); 0 if unknown.
double peak_resident_mib();

}  // namespace sss

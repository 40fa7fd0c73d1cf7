// The process's peak resident memory, measured per stretch of work: Linux keeps the peak
// (VmHWM in /proc/self/status) and lets a process reset it (writing 5 to /proc/self/clear_refs,
// Documentation/filesystems/proc.rst), so one process can report a peak for each row of a bench.
#pragma once

namespace sss {

// Freed memory stays with the process for its next allocations (glibc's malloc otherwise gives
// large blocks and the heap's free top back to the kernel). A frame allocates and frees tens of
// MiB from stage to stage; a page given back is zeroed and mapped again on its next touch, which
// costs about 3 us a page on the 2-core VM of docs/tradeoffs.md: the bunny's first STL build
// touched 2,000 fresh pages (8 MiB) that the frame's earlier stages had freed, about 8 ms.
void keep_freed_memory();

// Gives the freed memory back to the kernel, then resets the peak to the memory resident now:
// a stretch's peak counts what it holds, not what earlier stretches freed. False where the
// kernel does not allow the reset (then peak_resident_mib is the peak since the process started).
bool reset_peak_resident_memory();

// The peak resident memory in MiB since the last reset (or the start); 0 if unknown.
double peak_resident_mib();

}  // namespace sss

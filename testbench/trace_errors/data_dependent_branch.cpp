// Must not compile: a branch on traced data cannot be recorded as hardware (use hls::select).
#include "hls/trace.h"

hls::Traced clamp_to_one(const hls::Traced& x, const hls::Traced& one) {
  if (one < x) return one;  // error: TracedBool has no conversion to bool
  return x;
}

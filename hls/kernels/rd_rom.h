// Rd ROM kernel (paper 3.2): the dipole diffuse reflectance Rd(r) as a table of `entries.size()`
// RGB words over [0, r_max). Address = floor(r * address_scale) with address_scale =
// size / r_max (in scene units); r at or beyond r_max contributes zero. The contents are computed
// on the host in double precision (host/dipole.h) and converted to Num.
#pragma once

#include "hls/numeric.h"

#include <vector>

namespace hls {

template <class Num>
struct RdRom {
  std::vector<Rgb<Num>> entries;
  Num address_scale;  // table entries per scene unit of distance

  Rgb<Num> lookup(Num r) const {
    const uint32_t limit = static_cast<uint32_t>(entries.size());
    const uint32_t address = table_address(r * address_scale, limit);
    const Num zero(0.0f);
    return address < limit ? entries[address] : Rgb<Num>{zero, zero, zero};
  }
};

}  // namespace hls

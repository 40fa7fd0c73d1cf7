// A constant ROM: contents fixed before the kernel runs (built on the host), read by address.
// In hardware a block RAM with a registered read; an address at or beyond the end reads the
// `beyond` word given at construction (zero for the Rd table).
#pragma once

#include <cstdint>
#include <type_traits>
#include <vector>

namespace hls {

template <class T>
class Rom {
 public:
  Rom() = default;
  Rom(std::vector<T> words, T beyond) : words_(std::move(words)), beyond_(beyond) {}
  T read(uint32_t address) const { return address < words_.size() ? words_[address] : beyond_; }
  // An address that is not a plain integer (a traced one, hls/trace.h; one per SIMD lane,
  // hls/simd.h) reads through rom_read, found by argument-dependent lookup.
  template <class Index>
    requires(!std::is_integral_v<Index>)
  auto read(const Index& address) const {
    return rom_read(words_, beyond_, address);
  }
  uint32_t size() const { return static_cast<uint32_t>(words_.size()); }
  const std::vector<T>& words() const { return words_; }

 private:
  std::vector<T> words_;
  T beyond_{};
};

}  // namespace hls

// A constant ROM: contents fixed before the kernel runs (built on the host), read by address.
// In hardware a block RAM with a registered read; an address at or beyond the end reads the
// `beyond` word given at construction (zero for the Rd table).
#pragma once

#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

namespace hls {

template <class T>
class Rom {
 public:
  Rom() : contents_(2) {}
  // The words are kept with `beyond` after the last one, so that a read of a SIMD address clamped
  // to size() needs no mask (hls/simd.h), and a traced read lists the same words (hls/trace.h);
  // then one spare word, never read as a word, so that a SIMD read may load more bytes than a word
  // from any address (hls/simd.h reads an RGB word as a 16-byte row).
  Rom(std::vector<T> words, T beyond) : contents_(std::move(words)) {
    contents_.push_back(beyond);
    contents_.push_back(T{});
  }
  T read(uint32_t address) const { return contents_[address < size() ? address : size()]; }
  // An address that is not a plain integer (a traced one, hls/trace.h; one per SIMD lane,
  // hls/simd.h) reads through rom_read, found by argument-dependent lookup.
  template <class Index>
    requires(!std::is_integral_v<Index>)
  auto read(const Index& address) const {
    return rom_read(std::span<const T>(contents_.data(), size() + 1), address);
  }
  uint32_t size() const { return static_cast<uint32_t>(contents_.size() - 2); }
  std::span<const T> words() const { return {contents_.data(), size()}; }

 private:
  std::vector<T> contents_;  // the words, the word read beyond them, a spare word
};

}  // namespace hls

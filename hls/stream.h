// A bounded FIFO standing for a hardware stream (an AXI-Stream / ready-valid channel) in
// C-simulation. Writing to a full stream or reading an empty one is a design error in a
// dataflow pipeline (it would deadlock in hardware), so it throws instead of blocking.
#pragma once

#include <cstddef>
#include <deque>
#include <stdexcept>
#include <string>
#include <utility>

namespace hls {

template <class T>
class Stream {
 public:
  explicit Stream(std::string name, std::size_t capacity = SIZE_MAX)
      : name_(std::move(name)), capacity_(capacity) {}

  void write(const T& value) {
    if (items_.size() >= capacity_) throw std::logic_error("stream '" + name_ + "' is full");
    items_.push_back(value);
  }
  T read() {
    if (items_.empty()) throw std::logic_error("stream '" + name_ + "' read while empty");
    T value = std::move(items_.front());
    items_.pop_front();
    return value;
  }
  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::size_t capacity_;
  std::deque<T> items_;
};

}  // namespace hls

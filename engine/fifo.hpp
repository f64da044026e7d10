#pragma once
#include <cstddef>
#include <vector>

namespace traverse::engine {

// A first-in first-out queue on a power-of-two ring that grows when full; it stays small (the
// streams' lag and the history are bounded in time).
template <class T>
class Fifo {
 public:
  bool empty() const { return head_ == tail_; }
  std::size_t size() const { return tail_ - head_; }
  const T& front() const { return ring_[head_ & mask_]; }
  // i = 0 is the newest element.
  const T& from_back(std::size_t i) const { return ring_[(tail_ - 1 - i) & mask_]; }
  void pop_front() { ++head_; }
  void push_back(const T& v) {
    if (size() == ring_.size()) grow();
    ring_[tail_++ & mask_] = v;
  }

 private:
  void grow() {
    std::vector<T> bigger(ring_.empty() ? 64 : 2 * ring_.size());
    for (std::size_t i = head_; i != tail_; ++i) bigger[i - head_] = ring_[i & mask_];
    tail_ -= head_;
    head_ = 0;
    ring_.swap(bigger);
    mask_ = ring_.size() - 1;
  }
  std::vector<T> ring_;
  std::size_t head_ = 0, tail_ = 0, mask_ = 0;
};

}  // namespace traverse::engine

// app/seqlock.hpp — single-writer seqlock for a trivially copyable value: the writer never waits.
#pragma once
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace hc::app {

// The writer (vision thread) publishes without blocking; readers retry while a write is in
// progress, so a reader never sees half an update. Storage is atomic words (no data race in
// the C++ memory model, following Boehm, "Can seqlocks get along with programming language
// memory models?"). Thread safety: exactly one writer thread, any number of readers.
template <typename T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>);
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

 public:
  void store(const T& value) {
    std::uint64_t tmp[kWords] = {};
    std::memcpy(tmp, &value, sizeof(T));
    const std::uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);  // odd: write in progress
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(tmp[i], std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
  }
  // Returns the last complete value. Spins only while a store is in flight (microseconds).
  T load() const {
    std::uint64_t tmp[kWords];
    for (;;) {
      const std::uint32_t s1 = seq_.load(std::memory_order_acquire);
      if (s1 & 1u) continue;
      for (std::size_t i = 0; i < kWords; ++i) tmp[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s1) break;
    }
    T out;
    std::memcpy(&out, tmp, sizeof(T));
    return out;
  }
  std::uint32_t version() const { return seq_.load(std::memory_order_acquire) / 2; }

 private:
  std::atomic<std::uint32_t> seq_{0};
  std::atomic<std::uint64_t> words_[kWords] = {};
};

}  // namespace hc::app

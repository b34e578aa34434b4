// BAN_ARG: an option field with a chained setter and a getter, the way torch's TORCH_ARG works,
// for torch-free headers (libban's core includes no LibTorch header):
//   struct Options { BAN_ARG(double, ratio) = 0.4; };
//   Options().ratio(0.2).ratio()  // 0.2
#pragma once

#include <utility>

#define BAN_ARG(T, name)                                                \
 public:                                                                \
  inline auto name(const T& new_##name)->decltype(*this) { /* NOLINT */ \
    this->name##_ = new_##name;                                         \
    return *this;                                                       \
  }                                                                     \
  inline auto name(T&& new_##name)->decltype(*this) { /* NOLINT */      \
    this->name##_ = std::move(new_##name);                              \
    return *this;                                                       \
  }                                                                     \
  inline const T& name() const noexcept { /* NOLINT */                  \
    return this->name##_;                                               \
  }                                                                     \
  inline T& name() noexcept { /* NOLINT */                              \
    return this->name##_;                                               \
  }                                                                     \
                                                                        \
 private:                                                               \
  T name##_ /* NOLINT */

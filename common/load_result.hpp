#pragma once
// What every loader returns (gain sets, airframes, missions, scenarios, SIL
// models): the value, or the reason it was refused, naming the file and the
// field. One shape, so a caller checks every load the same way.
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace hfc::common {

template <class T>
struct LoadResult {
  std::optional<T> value;  ///< empty when refused
  std::string error;       ///< why, naming the file and the JSON path; empty when loaded

  static LoadResult refused(std::string why) { return {std::nullopt, std::move(why)}; }
  explicit operator bool() const noexcept { return value.has_value(); }
  const T& operator*() const noexcept { return *value; }
  T& operator*() noexcept { return *value; }
  const T* operator->() const noexcept { return &*value; }
  T* operator->() noexcept { return &*value; }
  /// The value; a refused load throws std::runtime_error with its reason
  /// (for callers that treat a refusal as fatal: tools, tests).
  const T& get() const {
    if (!value) throw std::runtime_error(error);
    return *value;
  }
  T& get() {
    if (!value) throw std::runtime_error(error);
    return *value;
  }
};

}  // namespace hfc::common

#pragma once
// Internal to the flight loaders (gain set, airframe): reading a parsed JSON
// document field by field, strictly. Every refusal is a strict::Refusal that
// carries the JSON path and the reason ("/content/vehicles/0/F/value/1: expected
// 8 elements, found 7"); the loaders catch it and return it as their error, so
// it never leaves them. Load time only: it allocates and throws.
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <span>
#include <string>

#include "common/json.hpp"

namespace hfc::common::strict {

using json::Value;

struct Refusal : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct At {
  std::string path;
  At operator/(const std::string& k) const { return {path + "/" + k}; }
  At operator/(std::size_t i) const { return {path + "/" + std::to_string(i)}; }
  [[noreturn]] void fail(const std::string& m) const { throw Refusal((path.empty() ? "/" : path) + ": " + m); }
};

inline const Value& member(const Value& o, const At& at, const char* key) {
  if (!o.is_object()) at.fail("expected an object");
  const Value* v = o.find(key);
  if (!v) at.fail(std::string("missing field \"") + key + "\"");
  return *v;
}

/// Refuses any key of `o` outside `keys` and `more` (a schema's lists).
inline void only_keys(const Value& o, const At& at, std::span<const char* const> keys, std::span<const char* const> more = {}) {
  if (!o.is_object()) at.fail("expected an object");
  for (const auto& m : o.as_object()) {
    bool known = false;
    for (const char* a : keys) known = known || m.key == a;
    for (const char* a : more) known = known || m.key == a;
    if (!known) (at / m.key).fail("unknown field");
  }
}
inline void only_keys(const Value& o, const At& at, std::initializer_list<const char*> keys) {
  only_keys(o, at, std::span<const char* const>(keys.begin(), keys.size()));
}

inline double number(const Value& v, const At& at) {
  if (!v.is_number()) at.fail("expected a number");
  const double x = v.as_double();
  if (!std::isfinite(x)) at.fail("not a finite number");
  return x;
}

inline int integer(const Value& v, const At& at, long lo, long hi) {
  if (!v.is_integer()) at.fail("expected an integer");
  const std::int64_t x = v.as_int();
  if (x < lo || x > hi) at.fail("integer " + std::to_string(x) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(x);
}

inline std::string string(const Value& v, const At& at) {
  if (!v.is_string()) at.fail("expected a string");
  return v.as_string();
}

inline bool boolean(const Value& v, const At& at) {
  if (!v.is_bool()) at.fail("expected true or false");
  return v.as_bool();
}

inline const Value::Array& array(const Value& v, const At& at, std::size_t size = static_cast<std::size_t>(-1)) {
  if (!v.is_array()) at.fail("expected an array");
  const Value::Array& a = v.as_array();
  if (size != static_cast<std::size_t>(-1) && a.size() != size)
    at.fail("expected " + std::to_string(size) + " elements, found " + std::to_string(a.size()));
  return a;
}

// {"value": x, "unit": u}: the unit must be the one the field is defined in.
inline double quantity(const Value& o, const At& at, const char* unit) {
  only_keys(o, at, {"value", "unit"});
  const std::string u = string(member(o, at, "unit"), at / "unit");
  if (u != unit) (at / "unit").fail("expected unit \"" + std::string(unit) + "\", found \"" + u + "\"");
  return number(member(o, at, "value"), at / "value");
}

inline double positive_quantity(const Value& o, const At& at, const char* unit) {
  const double x = quantity(o, at, unit);
  if (!(x > 0)) (at / "value").fail("must be positive");
  return x;
}

inline Eigen::MatrixXd matrix(const Value& o, const At& at, Eigen::Index rows, Eigen::Index cols) {
  only_keys(o, at, {"value", "unit"});
  string(member(o, at, "unit"), at / "unit");
  const At av = at / "value";
  const Value::Array& v = array(member(o, at, "value"), av, static_cast<std::size_t>(rows));
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const Value::Array& row = array(v[i], av / i, static_cast<std::size_t>(cols));
    for (Eigen::Index j = 0; j < cols; ++j) m(i, j) = number(row[j], av / i / j);
  }
  return m;
}

/// A {"value": [...], "unit": u} vector of `size` numbers; `unit`, where given, must be u.
inline Eigen::VectorXd vector(const Value& o, const At& at, Eigen::Index size, const char* unit = nullptr) {
  only_keys(o, at, {"value", "unit"});
  const std::string u = string(member(o, at, "unit"), at / "unit");
  if (unit && u != unit) (at / "unit").fail("expected unit \"" + std::string(unit) + "\", found \"" + u + "\"");
  const At av = at / "value";
  const Value::Array& v = array(member(o, at, "value"), av, static_cast<std::size_t>(size));
  Eigen::VectorXd x(size);
  for (Eigen::Index i = 0; i < size; ++i) x(i) = number(v[i], av / i);
  return x;
}

}  // namespace hfc::common::strict

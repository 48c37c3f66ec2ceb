#pragma once
// A small strict JSON reader and canonical writer for the flight module's
// loaders. Why not nlohmann (which the design side uses): a 3-D gain set holds
// megabytes of packed vertex values, and nlohmann's per-character string
// lexing made loading alone exceed the 100 ms budget; this reader scans
// strings and numbers in bulk (std::from_chars). It is also the single
// definition of the canonical form the gain-set digest is taken over.
//
// Accepted: RFC 8259 JSON with ASCII-only strings (escapes \uXXXX only below
// 0x80), nesting depth <= 64, no duplicate object keys. Integers without
// fraction or exponent that fit int64 are Int, other numbers Double.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace hfc::common::json {

struct Member;

class Value {
 public:
  enum class Type : std::uint8_t { Null, Bool, Int, Double, String, Array, Object };
  using Array = std::vector<Value>;
  using Object = std::vector<Member>;  ///< sorted by key (byte order)

  // Every member that touches the variant is defined below Member, which the
  // variant holds a vector of and which is incomplete here.
  Value();
  explicit Value(bool b);
  explicit Value(std::int64_t i);
  explicit Value(double d);
  explicit Value(std::string s);
  explicit Value(Array a);
  explicit Value(Object o);  ///< sorts the members by key
  ~Value();
  Value(const Value&);
  Value(Value&&) noexcept;
  Value& operator=(const Value&);
  Value& operator=(Value&&) noexcept;

  Type type() const;
  bool is_object() const { return type() == Type::Object; }
  bool is_array() const { return type() == Type::Array; }
  bool is_string() const { return type() == Type::String; }
  bool is_bool() const { return type() == Type::Bool; }
  bool is_integer() const { return type() == Type::Int; }
  bool is_number() const { return type() == Type::Int || type() == Type::Double; }

  /// Preconditions: the matching is_*() holds.
  bool as_bool() const;
  std::int64_t as_int() const;
  double as_double() const;  ///< an Int converted
  const std::string& as_string() const;
  const Array& as_array() const;
  const Object& as_object() const;

  /// Object member by key, nullptr if absent (or not an object).
  const Value* find(std::string_view key) const;

 private:
  std::variant<std::monostate, bool, std::int64_t, double, std::string, Array, Object> v_;
};

struct Member {
  std::string key;
  Value value;
};

inline Value::Value() = default;
inline Value::Value(bool b) : v_(b) {}
inline Value::Value(std::int64_t i) : v_(i) {}
inline Value::Value(double d) : v_(d) {}
inline Value::Value(std::string s) : v_(std::move(s)) {}
inline Value::Value(Array a) : v_(std::move(a)) {}
inline Value::~Value() = default;
inline Value::Value(const Value&) = default;
inline Value::Value(Value&&) noexcept = default;
inline Value& Value::operator=(const Value&) = default;
inline Value& Value::operator=(Value&&) noexcept = default;
inline Value::Type Value::type() const { return static_cast<Type>(v_.index()); }
inline bool Value::as_bool() const { return std::get<bool>(v_); }
inline std::int64_t Value::as_int() const { return std::get<std::int64_t>(v_); }
inline double Value::as_double() const { return is_integer() ? static_cast<double>(as_int()) : std::get<double>(v_); }
inline const std::string& Value::as_string() const { return std::get<std::string>(v_); }
inline const Value::Array& Value::as_array() const { return std::get<Array>(v_); }
inline const Value::Object& Value::as_object() const { return std::get<Object>(v_); }

struct ParseResult {
  std::optional<Value> value;
  std::string error;  ///< "line L, column C: what"
};

ParseResult parse(std::string_view text);

/// Compact, keys in byte order (as stored), strings with only \" \\ \b \f \n
/// \r \t and \u00XX escapes, Int in decimal, Double in the shortest form that
/// round-trips (std::to_chars).
void write_canonical(const Value& v, std::string& out);
std::string canonical(const Value& v);

}  // namespace hfc::common::json

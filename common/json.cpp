#include "common/json.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>

namespace hfc::common::json {

Value::Value(Object o) {
  std::sort(o.begin(), o.end(), [](const Member& a, const Member& b) { return a.key < b.key; });
  v_ = std::move(o);
}

const Value* Value::find(std::string_view key) const {
  if (!is_object()) return nullptr;
  const Object& o = as_object();
  const auto it = std::lower_bound(o.begin(), o.end(), key, [](const Member& m, std::string_view k) { return m.key < k; });
  return it != o.end() && it->key == key ? &it->value : nullptr;
}

namespace {

constexpr int kMaxDepth = 64;

class Parser {
 public:
  explicit Parser(std::string_view s) : s_(s) {}

  ParseResult run() {
    ParseResult r;
    Value v;
    skip_space();
    if (!value(v, 0)) return fail_result();
    skip_space();
    if (p_ != s_.size()) {
      fail("unexpected text after the document");
      return fail_result();
    }
    r.value = std::move(v);
    return r;
  }

 private:
  bool fail(const char* what) {
    if (error_.empty()) error_ = what;
    return false;
  }
  ParseResult fail_result() const {
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i < std::min(p_, s_.size()); ++i) {
      if (s_[i] == '\n') ++line, col = 1;
      else ++col;
    }
    return {std::nullopt, "line " + std::to_string(line) + ", column " + std::to_string(col) + ": " + error_};
  }
  void skip_space() {
    while (p_ < s_.size() && (s_[p_] == ' ' || s_[p_] == '\n' || s_[p_] == '\r' || s_[p_] == '\t')) ++p_;
  }
  bool literal(const char* word, std::size_t n) {
    if (s_.compare(p_, n, word) != 0) return fail("invalid literal");
    p_ += n;
    return true;
  }

  bool value(Value& out, int depth) {
    if (depth > kMaxDepth) return fail("nested deeper than 64 levels");
    if (p_ >= s_.size()) return fail("unexpected end of the document (truncated?)");
    switch (s_[p_]) {
      case '{': return object(out, depth);
      case '[': return array(out, depth);
      case '"': {
        std::string str;
        if (!string(str)) return false;
        out = Value(std::move(str));
        return true;
      }
      case 't': out = Value(true); return literal("true", 4);
      case 'f': out = Value(false); return literal("false", 5);
      case 'n': out = Value(); return literal("null", 4);
      default: return number(out);
    }
  }

  bool object(Value& out, int depth) {
    ++p_;
    Value::Object members;
    skip_space();
    if (p_ < s_.size() && s_[p_] == '}') {
      ++p_;
      out = Value(std::move(members));
      return true;
    }
    for (;;) {
      skip_space();
      if (p_ >= s_.size() || s_[p_] != '"') return fail(p_ >= s_.size() ? "unexpected end of the document (truncated?)" : "expected a key string");
      Member m;
      if (!string(m.key)) return false;
      skip_space();
      if (p_ >= s_.size() || s_[p_] != ':') return fail("expected ':' after the key");
      ++p_;
      skip_space();
      if (!value(m.value, depth + 1)) return false;
      members.push_back(std::move(m));
      skip_space();
      if (p_ >= s_.size()) return fail("unexpected end of the document (truncated?)");
      if (s_[p_] == ',') {
        ++p_;
        continue;
      }
      if (s_[p_] != '}') return fail("expected ',' or '}' in an object");
      ++p_;
      break;
    }
    std::sort(members.begin(), members.end(), [](const Member& a, const Member& b) { return a.key < b.key; });
    for (std::size_t i = 1; i < members.size(); ++i)
      if (members[i].key == members[i - 1].key) {
        error_ = "duplicate key \"" + members[i].key + "\"";
        return false;
      }
    out = Value(std::move(members));
    return true;
  }

  bool array(Value& out, int depth) {
    ++p_;
    Value::Array items;
    skip_space();
    if (p_ < s_.size() && s_[p_] == ']') {
      ++p_;
      out = Value(std::move(items));
      return true;
    }
    for (;;) {
      skip_space();
      items.emplace_back();
      if (!value(items.back(), depth + 1)) return false;
      skip_space();
      if (p_ >= s_.size()) return fail("unexpected end of the document (truncated?)");
      if (s_[p_] == ',') {
        ++p_;
        continue;
      }
      if (s_[p_] != ']') return fail("expected ',' or ']' in an array");
      ++p_;
      break;
    }
    out = Value(std::move(items));
    return true;
  }

  static int hex(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }

  bool string(std::string& out) {
    ++p_;
    for (;;) {
      // Bulk-copy the plain run up to the next quote, escape or forbidden byte.
      std::size_t q = p_;
      while (q < s_.size()) {
        const auto c = static_cast<unsigned char>(s_[q]);
        if (c == '"' || c == '\\' || c < 0x20 || c >= 0x80) break;
        ++q;
      }
      out.append(s_.data() + p_, q - p_);
      p_ = q;
      if (p_ >= s_.size()) return fail("unterminated string (truncated?)");
      const auto c = static_cast<unsigned char>(s_[p_]);
      if (c == '"') {
        ++p_;
        return true;
      }
      if (c < 0x20) return fail("control character in a string");
      if (c >= 0x80) return fail("non-ASCII byte in a string (gain sets are ASCII)");
      if (++p_ >= s_.size()) return fail("unterminated escape (truncated?)");
      switch (s_[p_]) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          if (p_ + 4 >= s_.size()) return fail("unterminated \\u escape (truncated?)");
          int code = 0;
          for (int k = 1; k <= 4; ++k) {
            const int h = hex(s_[p_ + k]);
            if (h < 0) return fail("invalid \\u escape");
            code = code * 16 + h;
          }
          if (code >= 0x80) return fail("\\u escape beyond ASCII (gain sets are ASCII)");
          out += static_cast<char>(code);
          p_ += 4;
          break;
        }
        default: return fail("invalid escape in a string");
      }
      ++p_;
    }
  }

  bool number(Value& out) {
    // Validate the JSON grammar first (from_chars alone would accept "+1", "01", ".5", "inf").
    const std::size_t start = p_;
    std::size_t q = p_;
    auto digit = [&](std::size_t i) { return i < s_.size() && s_[i] >= '0' && s_[i] <= '9'; };
    if (q < s_.size() && s_[q] == '-') ++q;
    if (!digit(q)) return fail("invalid value");
    if (s_[q] == '0') ++q;
    else while (digit(q)) ++q;
    bool integral = true;
    if (q < s_.size() && s_[q] == '.') {
      integral = false;
      ++q;
      if (!digit(q)) return fail("expected a digit after '.'");
      while (digit(q)) ++q;
    }
    if (q < s_.size() && (s_[q] == 'e' || s_[q] == 'E')) {
      integral = false;
      ++q;
      if (q < s_.size() && (s_[q] == '+' || s_[q] == '-')) ++q;
      if (!digit(q)) return fail("expected a digit in the exponent");
      while (digit(q)) ++q;
    }
    const char* first = s_.data() + start;
    const char* last = s_.data() + q;
    if (integral && !(q - start == 2 && s_[start] == '-' && s_[start + 1] == '0')) {  // "-0" stays a (negative zero) double
      std::int64_t i = 0;
      const auto r = std::from_chars(first, last, i);
      if (r.ec == std::errc() && r.ptr == last) {
        out = Value(i);
        p_ = q;
        return true;
      }
    }
    double d = 0;
    const auto r = std::from_chars(first, last, d);
    if (r.ec == std::errc::result_out_of_range || (r.ec == std::errc() && !std::isfinite(d))) return fail("number out of range (not finite)");
    if (r.ec != std::errc() || r.ptr != last) return fail("invalid number");
    out = Value(d);
    p_ = q;
    return true;
  }

  std::string_view s_;
  std::size_t p_ = 0;
  std::string error_;
};

void write_string(const std::string& s, std::string& out) {
  static constexpr char kHex[] = "0123456789abcdef";
  out += '"';
  std::size_t run = 0;  // start of the pending run of characters written as they are
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c != '"' && c != '\\') continue;
    out.append(s, run, i - run);
    run = i + 1;
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        out += "\\u00";
        out += kHex[c >> 4];
        out += kHex[c & 15];
    }
  }
  out.append(s, run, s.size() - run);
  out += '"';
}

}  // namespace

ParseResult parse(std::string_view text) { return Parser(text).run(); }

void write_canonical(const Value& v, std::string& out) {
  char buf[32];
  switch (v.type()) {
    case Value::Type::Null: out += "null"; return;
    case Value::Type::Bool: out += v.as_bool() ? "true" : "false"; return;
    case Value::Type::Int: {
      const auto r = std::to_chars(buf, buf + sizeof buf, v.as_int());
      out.append(buf, r.ptr);
      return;
    }
    case Value::Type::Double: {
      const auto r = std::to_chars(buf, buf + sizeof buf, v.as_double());
      out.append(buf, r.ptr);
      return;
    }
    case Value::Type::String: write_string(v.as_string(), out); return;
    case Value::Type::Array: {
      out += '[';
      bool first = true;
      for (const Value& x : v.as_array()) {
        if (!first) out += ',';
        first = false;
        write_canonical(x, out);
      }
      out += ']';
      return;
    }
    case Value::Type::Object: {
      out += '{';
      bool first = true;
      for (const Member& m : v.as_object()) {
        if (!first) out += ',';
        first = false;
        write_string(m.key, out);
        out += ':';
        write_canonical(m.value, out);
      }
      out += '}';
      return;
    }
  }
}

std::string canonical(const Value& v) {
  std::string s;
  write_canonical(v, s);
  return s;
}

}  // namespace hfc::common::json

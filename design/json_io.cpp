#include "design/json_io.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/atomic_write.hpp"
#include "common/read_file.hpp"
#include "synthesis/state_space.hpp"

namespace hfc::io {

std::string resolve_path(const std::string& spec_file, const std::string& name) {
  const std::filesystem::path p(name);
  if (p.is_absolute()) return p.string();
  return (std::filesystem::path(spec_file).parent_path() / p).lexically_normal().string();
}

void Where::fail(const std::string& message) const {
  throw DesignError(file + ": " + (path.empty() ? "/" : path) + ": " + message);
}

json read_json_file(const std::string& file) {
  const auto text = common::read_file(file);
  if (!text) throw DesignError(common::cannot_read(file));
  // nlohmann keeps the last of two equal keys; a spec that says a field twice is
  // ambiguous, so it is refused (as the flight reader refuses it), naming the key and where.
  std::vector<std::vector<std::string>> seen;  // per open object, its keys so far
  std::vector<std::string> path;               // the key each open object is under
  std::string last_key, duplicate;
  const json::parser_callback_t check = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        seen.emplace_back();
        path.push_back(last_key);
        break;
      case json::parse_event_t::object_end:
        if (!seen.empty()) seen.pop_back(), path.pop_back();
        break;
      case json::parse_event_t::key: {
        last_key = parsed.get<std::string>();
        auto& keys = seen.back();
        if (duplicate.empty() && std::find(keys.begin(), keys.end(), last_key) != keys.end()) {
          for (std::size_t i = 1; i < path.size(); ++i) duplicate += "/" + path[i];
          duplicate += "/" + last_key;
        }
        keys.push_back(last_key);
        break;
      }
      default:
        break;
    }
    return true;
  };
  json doc;
  try {
    doc = json::parse(*text, check);
  } catch (const json::exception& e) {  // syntax errors, and number overflow such as 1e999
    throw DesignError(file + ": not valid JSON: " + e.what());
  }
  if (!duplicate.empty()) throw DesignError(file + ": " + duplicate + ": the key appears twice in its object (which one is meant?)");
  return doc;
}

const json& member(const json& object, const Where& at, const std::string& key) {
  if (!object.is_object()) at.fail("expected an object");
  const auto it = object.find(key);
  if (it == object.end()) at.fail("missing required field \"" + key + "\"");
  return *it;
}

void only_keys(const json& object, const Where& at, std::initializer_list<const char*> allowed) {
  if (!object.is_object()) at.fail("expected an object");
  for (const auto& [key, value] : object.items()) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      (at / key).fail("unknown field (allowed here: " + list + ")");
    }
  }
}

double number(const json& v, const Where& at) {
  if (!v.is_number()) at.fail(std::string("expected a number, got ") + v.type_name() + " " + v.dump());
  const double d = v.get<double>();
  if (!std::isfinite(d)) at.fail("the number is not finite");
  return d;
}

double positive_number(const json& v, const Where& at) {
  const double d = number(v, at);
  if (!(d > 0)) at.fail("must be > 0, got " + v.dump());
  return d;
}

std::string string(const json& v, const Where& at) {
  if (!v.is_string()) at.fail(std::string("expected a string, got ") + v.type_name());
  return v.get<std::string>();
}

Eigen::MatrixXd matrix(const json& v, const Where& at, Eigen::Index rows, Eigen::Index cols) {
  if (!v.is_array()) at.fail(std::string("expected a matrix (array of rows), got ") + v.type_name());
  const auto r = static_cast<Eigen::Index>(v.size());
  if (rows >= 0 && r != rows)
    at.fail("expected " + std::to_string(rows) + " rows, got " + std::to_string(r));
  if (r == 0) return Eigen::MatrixXd(0, cols < 0 ? 0 : cols);
  if (!v[0].is_array()) (at / 0).fail("expected a row (array of numbers)");
  const auto c = static_cast<Eigen::Index>(v[0].size());
  if (cols >= 0 && c != cols)
    (at / 0).fail("expected " + std::to_string(cols) + " columns, got " + std::to_string(c));
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < r; ++i) {
    const json& row = v[i];
    if (!row.is_array()) (at / i).fail("expected a row (array of numbers)");
    if (static_cast<Eigen::Index>(row.size()) != c)
      (at / i).fail("row has " + std::to_string(row.size()) + " entries, expected " + std::to_string(c));
    for (Eigen::Index j = 0; j < c; ++j) m(i, j) = number(row[j], at / i / j);
  }
  return m;
}

Eigen::VectorXd vector(const json& v, const Where& at, Eigen::Index size) {
  if (!v.is_array()) at.fail(std::string("expected an array of numbers, got ") + v.type_name());
  if (size >= 0 && static_cast<Eigen::Index>(v.size()) != size)
    at.fail("expected " + std::to_string(size) + " entries, got " + std::to_string(v.size()));
  Eigen::VectorXd out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = number(v[i], at / i);
  return out;
}

json to_json(const Eigen::MatrixXd& m) {
  json a = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    a.push_back(row);
  }
  return a;
}

json to_json(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

json to_json(const Eigen::VectorXcd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back({v[i].real(), v[i].imag()});
  return a;
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  std::string error;
  if (!common::write_file_atomically(path, contents, error)) throw DesignError(error);
}

}  // namespace hfc::io

#pragma once
// Strict JSON reading for specs and models: every error names the file and the
// JSON path of the offending field; unknown fields are errors, so a typo never
// silently falls back to a default. Also the atomic file write used by every
// command that produces a file.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <initializer_list>
#include <string>

namespace hfc::io {

using nlohmann::json;

/// A position in a JSON document, for error messages: "file.json: /a/b/0".
struct Where {
  std::string file, path;
  Where operator/(const std::string& key) const { return {file, path + "/" + key}; }
  Where operator/(std::size_t index) const { return {file, path + "/" + std::to_string(index)}; }
  [[noreturn]] void fail(const std::string& message) const;
};

/// A file named inside `spec_file`: absolute as it is, else relative to spec_file's folder.
std::string resolve_path(const std::string& spec_file, const std::string& name);

/// Parses a file; a syntax error names the file, line and column.
json read_json_file(const std::string& file);

const json& member(const json& object, const Where& at, const std::string& key);
/// Rejects any key of `object` not in `allowed`, and a non-object.
void only_keys(const json& object, const Where& at, std::initializer_list<const char*> allowed);
double number(const json& v, const Where& at);  ///< finite number
double positive_number(const json& v, const Where& at);
std::string string(const json& v, const Where& at);
/// A rows x cols matrix as an array of rows; rows/cols < 0 means "any".
Eigen::MatrixXd matrix(const json& v, const Where& at, Eigen::Index rows = -1, Eigen::Index cols = -1);
Eigen::VectorXd vector(const json& v, const Where& at, Eigen::Index size = -1);

json to_json(const Eigen::MatrixXd& m);
json to_json(const Eigen::VectorXd& v);
json to_json(const Eigen::VectorXcd& v);  ///< [[re, im], ...]

/// Writes `contents` to `path` through a temporary file in the same directory
/// and rename(2), so a reader sees the old file or the whole new one, never a part.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace hfc::io

#include "design/mat_export.hpp"

#include <matio.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <variant>

#include "design/json_io.hpp"
#include "flight/gain_set.hpp"
#include "flight/telemetry_log.hpp"
#include "flight/vehicle_telemetry.hpp"
#include "synthesis/state_space.hpp"

namespace hfc::mat {

namespace {

// The value tree written to the file, built first so that nothing is written
// until every input has been read.
struct Value;
using Field = std::pair<std::string, Value>;
struct Matrix {
  std::size_t rows = 0, cols = 0;
  std::vector<double> data;  // column-major, as MATLAB stores it
};
struct Text {
  std::string s;
};
struct Logical {
  bool b;
};
struct Cell {
  std::vector<Value> items;
};
struct Struct {
  std::vector<Field> fields;
};
struct Value {
  std::variant<Matrix, Text, Logical, Cell, Struct> v;
};

Value scalar(double x) { return {Matrix{1, 1, {x}}}; }
Value text(std::string s) { return {Text{std::move(s)}}; }
Value column(std::vector<double> x) {
  const std::size_t n = x.size();
  return {Matrix{n, 1, std::move(x)}};
}
Value matrix(const Eigen::MatrixXd& m) {
  Matrix out{static_cast<std::size_t>(m.rows()), static_cast<std::size_t>(m.cols()), {}};
  out.data.assign(m.data(), m.data() + m.size());  // Eigen's default storage is column-major too
  return {std::move(out)};
}
Value strings(const std::vector<std::string>& v) {
  Cell c;
  for (const auto& s : v) c.items.push_back(text(s));
  return {std::move(c)};
}

// Adds a field under a unique MATLAB identifier.
void add(Struct& s, const std::string& name, Value v) {
  std::string id = matlab_identifier(name);
  std::set<std::string> taken;
  for (const Field& f : s.fields) taken.insert(f.first);
  for (int k = 2; taken.count(id); ++k) id = matlab_identifier(name).substr(0, 58) + "_" + std::to_string(k);
  s.fields.emplace_back(id, std::move(v));
}

Value from_json(const io::json& j) {
  if (j.is_object()) {
    Struct s;
    for (auto it = j.begin(); it != j.end(); ++it) add(s, it.key(), from_json(it.value()));
    return {std::move(s)};
  }
  if (j.is_array()) {
    bool numbers = true, rows = !j.empty();
    std::size_t width = 0;
    for (const auto& e : j) {
      numbers = numbers && e.is_number();
      bool row = e.is_array() && !e.empty();
      if (row) {
        for (const auto& x : e) row = row && x.is_number();
        row = row && (width == 0 || e.size() == width);
        width = e.size();
      }
      rows = rows && row;
    }
    if (numbers) {
      Matrix m{1, j.size(), {}};
      for (const auto& e : j) m.data.push_back(e.get<double>());
      return {std::move(m)};
    }
    if (rows) {
      Matrix m{j.size(), width, std::vector<double>(j.size() * width)};
      for (std::size_t r = 0; r < j.size(); ++r)
        for (std::size_t c = 0; c < width; ++c) m.data[c * j.size() + r] = j[r][c].get<double>();
      return {std::move(m)};
    }
    Cell c;
    for (const auto& e : j) c.items.push_back(from_json(e));
    return {std::move(c)};
  }
  if (j.is_string()) return text(j.get<std::string>());
  if (j.is_boolean()) return {Logical{j.get<bool>()}};
  if (j.is_number()) return scalar(j.get<double>());
  return {Matrix{0, 0, {}}};  // null
}

Value from_log(const flight::TelemetryRead& r) {
  Struct s, units, codes;
  for (std::size_t c = 0; c < r.fields.size(); ++c) {
    std::vector<double> x(r.samples.size());
    for (std::size_t k = 0; k < r.samples.size(); ++k) x[k] = r.samples[k][c];
    add(s, r.fields[c].name, column(std::move(x)));
    add(units, r.fields[c].name, text(r.fields[c].unit));
    if (const auto names = flight::telemetry_codes(r.fields[c].name); !names.empty()) add(codes, r.fields[c].name, strings(names));
  }
  add(s, "units", {std::move(units)});
  add(s, "codes", {std::move(codes)});
  return {std::move(s)};
}

Value from_gain_set(const flight::GainSet& g) {
  Struct s, vehicles;
  add(s, "schema", text(g.schema));
  add(s, "digest", text(g.digest));
  add(s, "created_utc", text(g.created_utc));
  add(s, "workbench_commit", text(g.workbench_commit));
  for (const flight::VehicleGains& v : g.vehicles) {
    Struct vs, subsystems, envelope;
    add(vs, "role", text(v.role));
    add(vs, "airframe", text(v.airframe));
    add(vs, "model_digest", text(v.model_digest));
    add(vs, "servo_limit_rad", scalar(v.servo_limit_rad));
    add(envelope, "altitude_min_m", scalar(v.envelope.altitude_min_m));
    add(envelope, "velocity_max_m_s", scalar(v.envelope.velocity_max_m_s));
    add(envelope, "yaw_rate_max_rad_s", scalar(v.envelope.yaw_rate_max_rad_s));
    add(envelope, "angle_max_rad", scalar(v.envelope.angle_max_rad));
    add(vs, "envelope", {std::move(envelope)});
    for (const flight::SubsystemGains& sub : v.subsystems) {
      Struct ss;
      for (const auto& [name, m] : {std::pair<const char*, const Eigen::MatrixXd*>{"A", &sub.A}, {"B", &sub.B}, {"C", &sub.C}, {"F", &sub.F}, {"G", &sub.G}})
        add(ss, name, matrix(*m));
      add(ss, "K_p", matrix(sub.K_p));
      add(ss, "k_p_nominal", scalar(sub.k_p_nominal));
      add(ss, "gamma", scalar(sub.gamma));
      add(ss, "gamma_star", scalar(sub.gamma_star));
      auto names = [](const std::vector<flight::NamedUnit>& v, bool unit) {
        std::vector<std::string> out;
        for (const auto& n : v) out.push_back(unit ? n.unit : n.name);
        return strings(out);
      };
      add(ss, "state_names", names(sub.states, false));
      add(ss, "state_units", names(sub.states, true));
      add(ss, "input_names", names(sub.inputs, false));
      add(ss, "input_units", names(sub.inputs, true));
      add(ss, "output_names", names(sub.outputs, false));
      add(ss, "output_units", names(sub.outputs, true));
      add(subsystems, sub.key, {std::move(ss)});
    }
    add(vs, "subsystems", {std::move(subsystems)});
    add(vehicles, v.id, {std::move(vs)});
  }
  add(s, "vehicles", {std::move(vehicles)});
  return {std::move(s)};
}

// libmatio's variables, freed with the tree that owns them (a struct or cell
// frees the fields it was given).
struct VarFree {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using Var = std::unique_ptr<matvar_t, VarFree>;

Var to_matvar(const char* name, const Value& v) {
  matvar_t* out = nullptr;
  if (const auto* m = std::get_if<Matrix>(&v.v)) {
    size_t dims[2] = {m->rows, m->cols};
    out = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(m->data.data()), 0);
  } else if (const auto* t = std::get_if<Text>(&v.v)) {
    size_t dims[2] = {1, t->s.size()};
    out = Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UTF8, 2, dims, const_cast<char*>(t->s.data()), 0);
  } else if (const auto* b = std::get_if<Logical>(&v.v)) {
    size_t dims[2] = {1, 1};
    unsigned char x = b->b;
    out = Mat_VarCreate(name, MAT_C_UINT8, MAT_T_UINT8, 2, dims, &x, MAT_F_LOGICAL);
  } else if (const auto* c = std::get_if<Cell>(&v.v)) {
    size_t dims[2] = {1, c->items.size()};
    out = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
    for (std::size_t i = 0; out && i < c->items.size(); ++i) Mat_VarSetCell(out, static_cast<int>(i), to_matvar(nullptr, c->items[i]).release());
  } else {
    const Struct& s = std::get<Struct>(v.v);
    std::vector<const char*> names;
    for (const Field& f : s.fields) names.push_back(f.first.c_str());
    names.push_back(nullptr);
    size_t dims[2] = {1, 1};
    out = Mat_VarCreateStruct2(name, 2, dims, names.data());
    for (const Field& f : s.fields)
      if (out) Mat_VarSetStructFieldByName(out, f.first.c_str(), 0, to_matvar(nullptr, f.second).release());
  }
  if (!out) throw DesignError(std::string("libmatio could not make the variable ") + (name ? name : "(a field)"));
  return Var(out);
}

// A JSON document starts with '{' or '[' (after white space); anything else is offered to the telemetry reader.
bool is_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char c = 0;
  while (in.get(c) && (c == ' ' || c == '\n' || c == '\r' || c == '\t')) {}
  return in && (c == '{' || c == '[');
}

}  // namespace

std::string matlab_identifier(const std::string& name) {
  std::string id;
  for (char c : name) id += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') && static_cast<unsigned char>(c) < 128 ? c : '_';
  if (id.empty() || !std::isalpha(static_cast<unsigned char>(id[0]))) id = "x" + id;
  return id.substr(0, 63);
}

std::vector<std::string> write_mat(const std::vector<std::string>& inputs, const std::string& out) {
  if (inputs.empty()) throw DesignError("hfc-design mat: no input files");
  Struct variables;
  std::vector<std::string> lines;
  for (const std::string& in : inputs) {
    const std::string stem = std::filesystem::path(in).stem().string();
    if (!std::filesystem::is_regular_file(in)) throw DesignError(in + ": no such file");
    if (!is_json(in)) {
      const flight::TelemetryRead r = flight::read_telemetry(in);
      if (!r.error.empty()) throw DesignError(r.error);
      add(variables, stem, from_log(r));
      lines.push_back(variables.fields.back().first + ": telemetry " + in + ", " + std::to_string(r.samples.size()) + " samples x " +
                      std::to_string(r.fields.size()) + " columns");
      continue;
    }
    const io::json j = io::read_json_file(in);
    if (j.is_object() && j.contains("schema") && j["schema"].is_string() && j["schema"].get<std::string>().rfind("hfc.gain_set/", 0) == 0) {
      const flight::GainSetLoad g = flight::load_gain_set(in);
      if (!g) throw DesignError("refused the gain set: " + g.error);
      add(variables, "gain_set", from_gain_set(*g));
      lines.push_back(variables.fields.back().first + ": gain set " + in + " (verified), " + std::to_string(g->vehicles.size()) + " vehicle(s)");
      continue;
    }
    add(variables, stem, from_json(j));
    lines.push_back(variables.fields.back().first + ": JSON " + in);
  }
  // Written under a temporary name beside `out`, renamed once complete.
  const std::filesystem::path target(out);
  const std::string tmp = (target.parent_path() / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()))).string();
  mat_t* file = Mat_CreateVer(tmp.c_str(), nullptr, MAT_FT_MAT5);
  if (!file) throw DesignError(out + ": cannot create the MAT-file");
  bool ok = true;
  try {
    for (const Field& f : variables.fields) ok = ok && Mat_VarWrite(file, to_matvar(f.first.c_str(), f.second).get(), MAT_COMPRESSION_ZLIB) == 0;
  } catch (...) {
    Mat_Close(file);
    std::remove(tmp.c_str());
    throw;
  }
  ok = Mat_Close(file) == 0 && ok;
  std::error_code ec;
  if (ok) std::filesystem::rename(tmp, target, ec);
  if (!ok || ec) {
    std::remove(tmp.c_str());
    throw DesignError(out + ": cannot write the MAT-file" + (ec ? " (" + ec.message() + ")" : std::string()));
  }
  return lines;
}

}  // namespace hfc::mat

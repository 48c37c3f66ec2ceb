#include "design/plant_model.hpp"

#include "design/json_io.hpp"
#include "flight/airframe.hpp"
#include "synthesis/state_space.hpp"

namespace hfc {
namespace {

std::vector<Signal> signals(const io::json& v, const io::Where& at) {
  if (!v.is_array() || v.empty()) at.fail("expected a non-empty array of {name, unit}");
  std::vector<Signal> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    io::only_keys(v[i], at / i, {"name", "unit", "role"});
    Signal s{io::string(io::member(v[i], at / i, "name"), at / i / "name"), io::string(io::member(v[i], at / i, "unit"), at / i / "unit"),
             v[i].contains("role") ? io::string(v[i]["role"], at / i / "role") : std::string()};
    if (const std::string e = flight::role_error(s); !e.empty()) (at / i).fail(e);
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace

const PlantSubsystem& PlantModel::subsystem(const std::string& key) const {
  for (const auto& s : subsystems)
    if (s.key == key) return s;
  throw DesignError(file + ": the model has no subsystem \"" + key + "\"");
}

PlantModel load_plant_model(const std::string& file) {
  const io::json j = io::read_json_file(file);
  const io::Where root{file, ""};
  // trim_attitude_rad: read and checked where the vehicle reads the model (flight/airframe.hpp), which every export asks.
  io::only_keys(j, root, {"schema", "name", "source", "servo_limit_rad", "trim_attitude_rad", "flight_envelope", "onboard_limits",
                          "subsystems", "provenance"});
  const std::string schema = io::string(io::member(j, root, "schema"), root / "schema");
  if (schema != "hfc.plant_model/1")
    (root / "schema").fail("unsupported schema \"" + schema + "\" (this build reads hfc.plant_model/1)");
  PlantModel m;
  m.file = file;
  m.name = io::string(io::member(j, root, "name"), root / "name");
  m.servo_limit_rad = io::positive_number(io::member(j, root, "servo_limit_rad"), root / "servo_limit_rad");

  const io::Where fe = root / "flight_envelope";
  const io::json& e = io::member(j, root, "flight_envelope");
  io::only_keys(e, fe, {"altitude_min_m", "velocity_max_m_s", "yaw_rate_max_rad_s", "angle_max_rad", "source"});
  m.envelope.altitude_min_m = io::number(io::member(e, fe, "altitude_min_m"), fe / "altitude_min_m");
  m.envelope.velocity_max_m_s = io::positive_number(io::member(e, fe, "velocity_max_m_s"), fe / "velocity_max_m_s");
  m.envelope.yaw_rate_max_rad_s =
      io::positive_number(io::member(e, fe, "yaw_rate_max_rad_s"), fe / "yaw_rate_max_rad_s");
  m.envelope.angle_max_rad = io::positive_number(io::member(e, fe, "angle_max_rad"), fe / "angle_max_rad");

  const io::Where ss = root / "subsystems";
  const io::json& subs = io::member(j, root, "subsystems");
  if (!subs.is_object() || subs.empty()) ss.fail("expected an object of subsystems");
  for (const auto& [key, s] : subs.items()) {
    const io::Where at = ss / key;
    io::only_keys(s, at, {"title", "states", "inputs", "disturbances", "outputs", "A", "B", "E", "C",
                          "provenance"});
    PlantSubsystem p;
    p.key = key;
    p.title = io::string(io::member(s, at, "title"), at / "title");
    p.states = signals(io::member(s, at, "states"), at / "states");
    p.inputs = signals(io::member(s, at, "inputs"), at / "inputs");
    p.disturbances = signals(io::member(s, at, "disturbances"), at / "disturbances");
    p.outputs = signals(io::member(s, at, "outputs"), at / "outputs");
    const auto n = static_cast<Eigen::Index>(p.states.size());
    const auto mu = static_cast<Eigen::Index>(p.inputs.size());
    const auto mw = static_cast<Eigen::Index>(p.disturbances.size());
    const auto py = static_cast<Eigen::Index>(p.outputs.size());
    p.A = io::matrix(io::member(s, at, "A"), at / "A", n, n);
    p.B = io::matrix(io::member(s, at, "B"), at / "B", n, mu);
    p.E = io::matrix(io::member(s, at, "E"), at / "E", n, mw);
    p.C = io::matrix(io::member(s, at, "C"), at / "C", py, n);
    if (py != mu) (at / "outputs").fail("as many tracked outputs as inputs are needed for the feedforward gain");
    m.subsystems.push_back(std::move(p));
  }
  return m;
}

}  // namespace hfc

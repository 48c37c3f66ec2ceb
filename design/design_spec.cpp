#include "design/design_spec.hpp"

#include <filesystem>

#include "design/json_io.hpp"
#include "design/plant_model.hpp"

namespace hfc {

DesignSpec load_design_spec(const std::string& file) {
  const io::json j = io::read_json_file(file);
  const io::Where root{file, ""};
  io::only_keys(j, root, {"schema", "description", "model", "reference", "simulation_step_s", "settling_band",
                          "disk_margin_skew", "gates", "subsystems"});
  const std::string schema = io::string(io::member(j, root, "schema"), root / "schema");
  if (schema != "hfc.design_spec/1")
    (root / "schema").fail("unsupported schema \"" + schema + "\" (this build reads hfc.design_spec/1)");
  DesignSpec d;
  d.file = file;
  d.model_file = io::resolve_path(file, io::string(io::member(j, root, "model"), root / "model"));
  if (j.contains("reference")) d.reference_file = io::resolve_path(file, io::string(j["reference"], root / "reference"));
  d.simulation_step_s = io::positive_number(io::member(j, root, "simulation_step_s"), root / "simulation_step_s");
  d.settling_band = io::positive_number(io::member(j, root, "settling_band"), root / "settling_band");
  if (d.settling_band >= 1) (root / "settling_band").fail("must be a fraction below 1");
  if (j.contains("disk_margin_skew")) {
    d.disk_margin_skew = io::number(j["disk_margin_skew"], root / "disk_margin_skew");
    if (!(d.disk_margin_skew > -1 && d.disk_margin_skew < 1)) (root / "disk_margin_skew").fail("must be in (-1, 1)");
  }
  if (j.contains("gates")) {
    const io::Where gw = root / "gates";
    const io::json& g = j["gates"];
    io::only_keys(g, gw, {"min_disk_margin", "min_gain_margin_db", "min_phase_margin_deg", "max_overshoot",
                          "max_gust_attenuation", "min_damping_ratio", "settled_within_fraction"});
    auto opt = [&](const char* name, double& field, bool positive) {
      if (!g.contains(name)) return;
      field = positive ? io::positive_number(g[name], gw / name) : io::number(g[name], gw / name);
    };
    opt("min_disk_margin", d.gates.min_disk_margin, false);
    opt("min_gain_margin_db", d.gates.min_gain_margin_db, false);
    opt("min_phase_margin_deg", d.gates.min_phase_margin_deg, false);
    opt("max_overshoot", d.gates.max_overshoot, true);
    opt("max_gust_attenuation", d.gates.max_gust_attenuation, true);
    opt("min_damping_ratio", d.gates.min_damping_ratio, false);
    opt("settled_within_fraction", d.gates.settled_within_fraction, true);
    if (d.gates.min_disk_margin < 0 || d.gates.min_disk_margin >= 2) (gw / "min_disk_margin").fail("must be in [0, 2)");
    if (d.gates.min_damping_ratio < 0 || d.gates.min_damping_ratio >= 1) (gw / "min_damping_ratio").fail("must be in [0, 1)");
    if (d.gates.settled_within_fraction > 1) (gw / "settled_within_fraction").fail("must be at most 1");
    if (d.gates.min_phase_margin_deg < 0 || d.gates.min_phase_margin_deg >= 180)
      (gw / "min_phase_margin_deg").fail("must be in [0, 180)");
  }

  const io::Where ss = root / "subsystems";
  const io::json& subs = io::member(j, root, "subsystems");
  if (!subs.is_object() || subs.empty()) ss.fail("expected an object of subsystems");
  for (const auto& [key, s] : subs.items()) {
    const io::Where at = ss / key;
    io::only_keys(s, at, {"C12", "D12", "weights_provenance", "gamma_search", "outer_loop", "inner_loop_response",
                          "outer_loop_response"});
    SubsystemSpec p;
    p.key = key;
    p.C12 = io::matrix(io::member(s, at, "C12"), at / "C12");
    p.D12 = io::matrix(io::member(s, at, "D12"), at / "D12");

    const io::Where g = at / "gamma_search";
    const io::json& gs = io::member(s, at, "gamma_search");
    io::only_keys(gs, g, {"upper_bound", "relative_tolerance", "margin", "relative_margin"});
    p.gamma_search.upper_bound = io::positive_number(io::member(gs, g, "upper_bound"), g / "upper_bound");
    p.gamma_search.relative_tolerance =
        io::positive_number(io::member(gs, g, "relative_tolerance"), g / "relative_tolerance");
    if (p.gamma_search.relative_tolerance >= 1e-1) (g / "relative_tolerance").fail("must be below 0.1");
    // gamma = gamma* + max(margin, relative_margin gamma*): an absolute margin
    // alone (the thesis's +0.01) keeps its meaning; neither given: 5 %.
    p.gamma_search.margin = gs.contains("margin") ? io::positive_number(gs["margin"], g / "margin") : 0.0;
    p.gamma_search.relative_margin = gs.contains("relative_margin")
                                         ? io::positive_number(gs["relative_margin"], g / "relative_margin")
                                         : (gs.contains("margin") ? 0.0 : 0.05);
    if (p.gamma_search.relative_margin >= 1) (g / "relative_margin").fail("must be a fraction below 1");

    const io::Where o = at / "outer_loop";
    const io::json& ol = io::member(s, at, "outer_loop");
    io::only_keys(ol, o, {"k_p_nominal", "k_max", "K_p", "K_p_probes"});
    p.k_p_nominal = io::positive_number(io::member(ol, o, "k_p_nominal"), o / "k_p_nominal");
    p.k_max = io::positive_number(io::member(ol, o, "k_max"), o / "k_max");
    if (p.k_max < p.k_p_nominal) (o / "k_max").fail("must be at least k_p_nominal");
    p.K_p = io::vector(io::member(ol, o, "K_p"), o / "K_p");
    if (ol.contains("K_p_probes")) {
      const io::json& pr = ol["K_p_probes"];
      if (!pr.is_array()) (o / "K_p_probes").fail("expected an array of diagonals");
      for (std::size_t i = 0; i < pr.size(); ++i) p.K_p_probes.push_back(io::vector(pr[i], o / "K_p_probes" / i));
    }

    const io::Where in = at / "inner_loop_response";
    const io::json& ir = io::member(s, at, "inner_loop_response");
    io::only_keys(ir, in, {"x0", "gust", "duration_s"});
    p.x0 = io::vector(io::member(ir, in, "x0"), in / "x0");
    p.inner_duration_s = io::positive_number(io::member(ir, in, "duration_s"), in / "duration_s");
    const io::Where gw = in / "gust";
    const io::json& gj = io::member(ir, in, "gust");
    io::only_keys(gj, gw, {"shape", "amplitude_m_s", "start_s", "duration_s"});
    if (io::string(io::member(gj, gw, "shape"), gw / "shape") != "one_minus_cos")
      (gw / "shape").fail("the only gust shape supported is \"one_minus_cos\"");
    p.gust.amplitude = io::vector(io::member(gj, gw, "amplitude_m_s"), gw / "amplitude_m_s");
    p.gust.start_s = io::number(io::member(gj, gw, "start_s"), gw / "start_s");
    p.gust.duration_s = io::positive_number(io::member(gj, gw, "duration_s"), gw / "duration_s");

    const io::Where out = at / "outer_loop_response";
    const io::json& orr = io::member(s, at, "outer_loop_response");
    io::only_keys(orr, out, {"reference", "duration_s"});
    p.reference_step = io::vector(io::member(orr, out, "reference"), out / "reference");
    p.outer_duration_s = io::positive_number(io::member(orr, out, "duration_s"), out / "duration_s");
    // Limits checked before any work (docs/design-spec.md): each response is
    // simulated step by step, so its length in steps is bounded.
    for (const auto& [field, duration] : {std::pair{"inner_loop_response/duration_s", p.inner_duration_s},
                                          std::pair{"outer_loop_response/duration_s", p.outer_duration_s}}) {
      if (duration > kMaxResponseDuration_s)
        (at / field).fail(io::json(duration).dump() + " s, more than the " + io::json(kMaxResponseDuration_s).dump() + " s a response may last");
      if (duration / d.simulation_step_s > kMaxSimulationSteps)
        (root / "simulation_step_s").fail(io::json(d.simulation_step_s).dump() + " s makes " + at.path + "/" + field + " " +
                                          io::json(duration / d.simulation_step_s).dump() + " steps, more than " +
                                          std::to_string(static_cast<long>(kMaxSimulationSteps)));
    }
    d.subsystems.push_back(std::move(p));
  }
  return d;
}

void check_against_model(const DesignSpec& spec, const PlantModel& model) {
  const io::Where root{spec.file, "/subsystems"};
  for (const SubsystemSpec& s : spec.subsystems) {
    const io::Where at = root / s.key;
    bool found = false;
    for (const auto& m : model.subsystems) found = found || m.key == s.key;
    if (!found) at.fail("the model " + model.file + " has no subsystem of this name");
    const PlantSubsystem& p = model.subsystem(s.key);
    const auto n = p.A.rows(), m = p.B.cols(), y = p.C.rows(), w = p.E.cols();
    auto need = [&](const std::string& field, Eigen::Index got_r, Eigen::Index got_c, Eigen::Index want_r,
                    Eigen::Index want_c) {
      if ((want_r >= 0 && got_r != want_r) || got_c != want_c)
        (at / field).fail("is " + std::to_string(got_r) + "x" + std::to_string(got_c) + ", the model needs " +
                          (want_r >= 0 ? std::to_string(want_r) : std::string("any")) + "x" +
                          std::to_string(want_c));
    };
    need("C12", s.C12.rows(), s.C12.cols(), -1, n);
    need("D12", s.D12.rows(), s.D12.cols(), s.C12.rows(), m);
    need("outer_loop/K_p", s.K_p.size(), 1, y, 1);
    for (std::size_t i = 0; i < s.K_p_probes.size(); ++i)
      need("outer_loop/K_p_probes/" + std::to_string(i), s.K_p_probes[i].size(), 1, y, 1);
    need("inner_loop_response/x0", s.x0.size(), 1, n, 1);
    need("inner_loop_response/gust/amplitude_m_s", s.gust.amplitude.size(), 1, w, 1);
    need("outer_loop_response/reference", s.reference_step.size(), 1, y, 1);
  }
}

}  // namespace hfc

#pragma once
// The design-to-flight contract, design side: build every part of a gain set
// from a gain-set spec (the Chapter 2 design, the formation abstraction and its
// supervisor), judge it with the export checks, and write the file only when
// all of them pass. Format: docs/gain-set.md; the flight side reads it with
// flight/gain_set.hpp.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "analysis/hold_wind.hpp"
#include "design/design_spec.hpp"
#include "design/formation_design.hpp"
#include "design/margin_report.hpp"
#include "design/plant_model.hpp"
#include "flight/airframe.hpp"
#include "flight/gain_set.hpp"
#include "synthesis/des/automaton.hpp"
#include "synthesis/des/formation_supervisors.hpp"

namespace hfc {

struct GainSetSpec {
  std::string file, design_spec_file, formation_spec_file;  ///< formation: empty = no follower formation
  struct Vehicle {
    std::string id, role;
    /// A follower's slot relative to the leader (north, east, up; m):
    /// interface.desired_offset_m, or its slot of interface.shape.
    Eigen::Vector3d slot_m = Eigen::Vector3d::Zero();
    /// Its reference (flight::FormationGains::reference): "leader", or with
    /// interface.references "chain" the follower listed before it.
    std::string reference = "leader";
    /// Its desired position relative to its reference: the slot, or in a
    /// chain the slot less the reference's slot (what the set carries).
    Eigen::Vector3d desired_offset_m = Eigen::Vector3d::Zero();
  };
  std::vector<Vehicle> vehicles;
  flight::CoordinationParameters coordination;
  double tau_d_s = 0, smoothing_s = 0;
  /// interface.shape: the followers, in the order listed, take its slots
  /// (synthesis/formation/formation_shape.hpp); absent: one desired_offset_m for all.
  std::optional<formation::FormationShape> shape;
  /// interface.references "chain": follower k + 1 (listed order) references follower k.
  bool chain = false;
  /// The detector's hysteresis, sized from the relative-position estimate's
  /// error statistics (docs/gain-set.md "interface"): absent, 0 (the thesis's detector).
  struct DetectionBand {
    double relative_error_sigma_m = 0;  ///< per axis, of the follower's estimate relative to the leader's
    double correlation_s = 0;           ///< of that error (first-order Gauss-Markov)
    double sigmas = 0;                  ///< how many standard deviations the band covers
  };
  std::optional<DetectionBand> detection_band;
  double detection_band_m = 0;  ///< detection_band_width(*detection_band, tau_d_s), or 0
  /// interface.max_time_to_ring1_s: the time-to-ring-1 bound (2-D sets) must
  /// not exceed it (docs/gain-set.md); absent, a finite bound suffices.
  std::optional<double> max_time_to_ring1_s;
  /// The export gate (docs/campaign.md "Export gate"): a campaign the set must
  /// clear before it is written; its figures and digest go into the validation.
  struct CampaignGate {
    std::string spec_file;
    std::optional<double> min_success_rate, min_separation_m;  ///< at least one
  };
  std::optional<CampaignGate> campaign;
};

/// Throws DesignError naming the file and field.
GainSetSpec load_gain_set_spec(const std::string& file);

/// The band b = k sigma sqrt(2 (1 - exp(-tau_d / T))): k standard deviations
/// of the change of a Gauss-Markov error (sigma, correlation T) over the
/// detection delay tau_d, i.e. how far the error alone moves the estimate
/// while a new cell is held (docs/flight.md "Detector").
double detection_band_width(const GainSetSpec::DetectionBand& b, double tau_d_s);

/// Everything the checks judge and the file carries. Tests may alter a
/// candidate (an unstable F, an uncontrollable supervisor) to see it refused.
struct GainSetCandidate {
  DesignSpec design_spec;
  PlantModel model;
  flight::AirframeLoad airframe;  ///< the same model file as the flight side reads it (its digest goes into the set)
  MarginReport design;
  std::vector<flight::SubsystemGains> subsystems;  ///< as they go into the file
  std::vector<double> k_p_nominal;                 ///< per subsystem, for the ||G22|| box

  std::optional<FormationSpec> formation_spec;
  std::optional<FormationReport> formation;  ///< empty if the formation design failed
  std::string formation_error;               ///< why it failed
  des::CellGraph cells;
  des::Automaton plant, closed_loop;
  double detection_band_m = 0;               ///< the spec's, for the checks
  double tau_d_s = 0, smoothing_s = 0;       ///< the spec's, for the switch-blend check
  /// The followers' desired offsets (the spec's): where the leader sits in each one's partition, for the
  /// reach-time check (the alarm is raised only where the leader is in the way).
  std::vector<Eigen::Vector3d> follower_offsets_m;
  std::optional<double> max_time_to_ring1_s;  ///< the spec's, for the reach-time check
  /// The deepest follower's place in its chain of references (1: every
  /// follower references the leader; 0: no follower): its command is the
  /// leader's speed plus this many times the bound's (flight::chain_depth).
  int chain_depth = 0;
  flight::CoordinationParameters coordination;  ///< the spec's, for the position-hold check
  std::string supervisor_error;              ///< why the DES model could not be built, if so
};

/// Runs the design, the formation abstraction and the supervisor synthesis.
/// A failure of the formation design is recorded, not thrown: it becomes a failed check.
GainSetCandidate build_gain_set_candidate(const GainSetSpec& spec, const std::function<void(const std::string&)>& progress = {});
/// The steady wind the set's position hold rejects without dragging its
/// reference (analysis/hold_wind.hpp), at the spec's band and Vel command,
/// from the model's wind disturbances (roles wind_u, wind_v) and the designed
/// gains. held_horizontal is false without a horizontal hold. Throws
/// DesignError for a loop with no settled state.
analysis::HoldWindAuthority position_hold_wind_authority(const GainSetCandidate& c);
/// The formation part alone (replacing any): table, validation, simulation, plant and supervisor.
void attach_formation(GainSetCandidate& c, const FormationSpec& spec, const std::function<void(const std::string&)>& progress = {});

/// The formation as it goes into the file: partition, velocity bound, labels
/// and every validated vertex-table entry (cells numbered ring-major as in
/// docs/gain-set.md); tau_d, smoothing, offset and the supervisor are not
/// filled. Precondition: c.formation holds a design.
flight::FormationGains formation_gains(const GainSetCandidate& c);

struct ExportOptions {
  /// Accept a K_p outside the ||G22|| guaranteed box if the loop is stable by
  /// eigenvalues; recorded in the file (kp_override) and the validation summary.
  bool kp_override = false;
  std::string created_utc;  ///< empty: now
  /// The gate's campaign: its journal and results go here (empty: beside `out`, as OUT.campaign/).
  std::string campaign_dir;
  std::function<void(const std::string&)> progress;  ///< the campaign's progress lines
};

/// The export checks of docs/gain-set.md, each with its figure and verdict.
std::vector<flight::ValidationItem> check_gain_set_candidate(const GainSetCandidate& c, const ExportOptions& o);

/// The whole file text (digest included) for a candidate whose checks all passed.
std::string gain_set_document(const GainSetSpec& spec, const GainSetCandidate& c,
                              const std::vector<flight::ValidationItem>& checks, const ExportOptions& o);

struct ExportResult {
  std::vector<flight::ValidationItem> checks;
  bool written = false;
  std::string digest;
};

/// Checks, and only if every check passes writes `out` atomically. With a
/// campaign gate, the set is first built and loaded without the gate's checks,
/// the campaign flies that set, and its checks (figures, the campaign's digest
/// and the digest of the set it flew) join the validation of the file written.
ExportResult export_gain_set(const GainSetSpec& spec, const GainSetCandidate& c, const std::string& out,
                             const ExportOptions& o);

/// The gate's campaign flown on `g` (journal and results in `dir`, resumable):
/// one check per requirement, with the figure, the campaign's digest and g's.
std::vector<flight::ValidationItem> campaign_gate_checks(const GainSetSpec& spec, const flight::GainSet& g, const std::string& dir,
                                                         const std::function<void(const std::string&)>& progress = {});

}  // namespace hfc

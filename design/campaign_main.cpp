// hfc-campaign: robustness campaigns and worst-case search (docs/campaign.md).
//
//   hfc-campaign SPEC --gains GAINSET --out DIR [--threads N] [--no-search] [--quiet]
//       flies the campaign's Monte-Carlo samples (all cores by default; resumes
//       from DIR's journal), then its worst-case search; writes DIR/samples.csv,
//       samples.json, campaign.json, report.html and worst/*.json (scenarios hfc-fly replays).
//       Exit 0 when the campaign meets its criteria (or states none), 1 when not.
//       Under mpirun (built with MPI) the samples are spread over the ranks and
//       rank 0 merges them.
//   hfc-campaign scenario SPEC --gains GAINSET --sample N --out FILE
//       the scenario of sample N, to replay it: hfc-fly run FILE --gains GAINSET ...
//
// The gain set is loaded with the flight loader (digest and consistency
// checked); a campaign judges a design, so a signature is not asked for.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "design/campaign.hpp"
#include "design/campaign_report.hpp"
#include "design/json_io.hpp"
#include "synthesis/state_space.hpp"

#ifdef HFC_WITH_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only (OpenMPI's deprecated C++ bindings need their own library)
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace {

using namespace hfc::campaign;

hfc::flight::GainSet gain_set(const std::string& path) {
  hfc::flight::GainSetLoad g = hfc::flight::load_gain_set(path);
  if (!g) throw hfc::DesignError("the gain set is refused: " + g.error);
  return std::move(*g);
}

struct Args {
  std::string spec, gains, out;
  int threads = 0;
  long sample = -1, max_new = -1;
  bool search = true, quiet = false;
};

int scenario(const Args& a) {
  const CampaignSpec c = load_campaign_spec(a.spec);
  const hfc::flight::GainSet g = gain_set(a.gains);
  const long total = c.samples_per_scenario * static_cast<long>(c.scenarios.size());
  if (a.sample >= total) throw hfc::DesignError("--sample " + std::to_string(a.sample) + ": the campaign has samples 0 to " + std::to_string(total - 1));
  hfc::io::write_file_atomically(a.out, point_scenario(c, g, monte_carlo_point(c, a.sample)).dump(1) + "\n");
  std::cout << "wrote " << a.out << " (sample " << a.sample << "); replay: hfc-fly run " << a.out << " --gains " << a.gains
            << " --development-keys --out DIR\n";
  return 0;
}

#ifdef HFC_WITH_MPI
// Rank 0 receives every other rank's newly flown rows (one JSON line each).
void merge_ranks(const CampaignSpec& c, CampaignResult& r, int rank, int ranks) {
  std::string mine;
  if (rank != 0)
    for (const SampleResult& s : r.rows) mine += s.to_json().dump() + "\n";
  int size = static_cast<int>(mine.size());
  std::vector<int> sizes(static_cast<std::size_t>(ranks)), offsets(static_cast<std::size_t>(ranks));
  MPI_Gather(&size, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string all;
  if (rank == 0) {
    int total = 0;
    for (int i = 0; i < ranks; ++i) offsets[static_cast<std::size_t>(i)] = total, total += sizes[static_cast<std::size_t>(i)];
    all.resize(static_cast<std::size_t>(total));
  }
  MPI_Gatherv(mine.data(), size, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  if (rank != 0) return;
  std::size_t start = 0;
  while (start < all.size()) {
    const std::size_t end = all.find('\n', start);
    r.rows.push_back(SampleResult::from_json(hfc::io::json::parse(all.substr(start, end - start))));
    start = end + 1;
  }
  seal(c, r);
}
#endif

int campaign(const Args& a, int rank, int ranks) {
  const CampaignSpec c = load_campaign_spec(a.spec);
  const hfc::flight::GainSet g = gain_set(a.gains);
  CampaignOptions o;
  o.threads = a.threads;
  o.out_dir = a.out;
  o.max_new_samples = a.max_new;
  o.rank = rank, o.ranks = ranks;
  if (!a.quiet) o.progress = [rank, ranks](const std::string& line) {
    std::cerr << (ranks > 1 ? "[rank " + std::to_string(rank) + "] " : std::string()) << line << "\n";
  };
  CampaignResult r = run_campaign(c, g, o);
#ifdef HFC_WITH_MPI
  if (ranks > 1) merge_ranks(c, r, rank, ranks);
#endif
  if (rank != 0) return 0;
  if (!r.complete) {
    std::cerr << "hfc-campaign: stopped with " << r.rows.size() << " of " << c.samples_per_scenario * static_cast<long>(c.scenarios.size())
              << " samples flown; run the same command again to fly the rest (the journal in " << a.out << " keeps them)\n";
    return 1;
  }
  const Aggregate agg = aggregate(c, r.rows);
  std::optional<SearchResult> search;
  if (a.search && c.search.enabled) search = worst_case_search(c, g, r.rows, o.progress);
  write_results(c, g, r, agg, search, a.out);
  write_campaign_report(c, g, r, agg, a.out);
  const auto pct = [](double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", 100 * x);
    return std::string(b);
  };
  std::cout << c.name << ": " << agg.samples << " samples (" << r.resumed << " from the journal, " << r.flown << " flown now)\n"
            << "  success (reached ring 1, kept within ring " << c.kept_ring << ", no fault): " << agg.success.successes << " of "
            << agg.samples << " = " << pct(agg.success.rate) << " %, " << pct(c.confidence) << " % interval [" << pct(agg.success.lo) << ", "
            << pct(agg.success.hi) << "] %\n";
  if (agg.reached > 0)
    std::cout << "  time to ring 1: median " << agg.time_to_ring1_p50_s << " s, 90 % " << agg.time_to_ring1_p90_s << " s, max "
              << agg.time_to_ring1_max_s << " s\n";
  if (agg.reach_bound_judged > 0)
    std::cout << "  against the abstraction's time-to-ring-1 bound of each start: " << agg.reach_bound_over << " of " << agg.reach_bound_judged
              << " judged samples over it, the largest at " << pct(agg.worst_reach_bound_ratio) << " % (sample " << agg.worst_reach_bound_index << ")\n";
  if (std::isnan(agg.worst_separation_m))
    std::cout << "  worst true separation: LOST (not a number: a true state went non-finite) in sample " << agg.worst_separation_index << "\n";
  else if (agg.worst_separation_m >= 0)
    std::cout << "  worst true separation: " << agg.worst_separation_m << " m (sample " << agg.worst_separation_index << ")\n";
  if (std::isnan(agg.worst_obstacle_clearance_m))
    std::cout << "  least obstacle clearance: LOST (not a number) in sample " << agg.worst_obstacle_clearance_index << "\n";
  else if (std::isfinite(agg.worst_obstacle_clearance_m))
    std::cout << "  least obstacle clearance: " << agg.worst_obstacle_clearance_m << " m (sample " << agg.worst_obstacle_clearance_index << ")\n";
  if (agg.worst_leader_hold_drag_index >= 0)
    std::cout << "  largest leader hold drag: " << agg.worst_leader_hold_drag_m << " m (sample " << agg.worst_leader_hold_drag_index << ")\n";
  if (!std::isnan(agg.worst_velocity_margin_m_s))
    std::cout << "  least margin to the velocity bound: " << agg.worst_velocity_margin_m_s << " m/s (sample " << agg.worst_velocity_margin_index << ")\n";
  if (agg.detections > 0)
    std::cout << "  detections: " << agg.detections << ", " << agg.off_model_detections << " off the supervisor's model; switch blends cut: "
              << agg.blend_cuts << " vertices in " << agg.samples_with_blend_cuts << " samples\n";
  std::cout << "  faults: " << agg.faults;
  for (const auto& [cause, n] : agg.faults_by_cause) std::cout << (cause == agg.faults_by_cause.begin()->first ? " (" : ", ") << cause << " " << n;
  std::cout << (agg.faults_by_cause.empty() ? "" : ")") << "\n";
  if (search)
    std::cout << "  worst-case search (" << search->global_method << " + sbplx, " << search->evaluations << " evaluations): "
              << to_string(c.search.criterion) << " objective " << search->worst.objective(c.search.criterion)
              << (search->worst.success ? "" : " (a failure)") << "; Monte-Carlo's worst rank on the same budget: " << search->monte_carlo_worst
              << " (sample " << search->monte_carlo_worst_index << "; rank = objective, less 1e6 for a failure)\n";
  std::cout << "  wrote " << a.out << "/campaign.json, samples.csv, samples.json, report.html, worst/\n";
  if (const std::string why = criteria_verdict(c, agg); !why.empty()) {
    std::cout << "  NOT CLEARED: " << why << "\n";
    return 1;
  }
  if (c.min_success_rate || c.min_separation_m) std::cout << "  criteria met\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int rank = 0, ranks = 1;
#ifdef HFC_WITH_MPI
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
#endif
  int rc = 0;
  bool threw = false;
  try {
    // The command line (CLI11): --help on stdout with exit 0, --version, --opt=value; a malformed line exits 2.
    CLI::App app{"hfc-campaign: robustness campaigns and worst-case search over a gain set (docs/campaign.md)", "hfc-campaign"};
    app.require_subcommand(0, 1);
    app.set_version_flag("--version", std::string("hfc-campaign ") + HFC_GIT_COMMIT + "; campaign specs hfc.campaign/1, results hfc.campaign_result/1");
    app.footer("Exit status: 0 the campaign meets its criteria (or states none), 1 it does not or bad input (named), 2 usage, 3 internal error.\n"
               "Under mpirun (built with MPI) the samples are spread over the ranks and rank 0 merges them.");
    Args run, one;
    bool no_search = false;
    app.add_option("spec", run.spec, "the campaign spec");
    app.add_option("--gains", run.gains, "the gain set (the flight loader checks it)");
    app.add_option("--out", run.out, "the campaign folder (its journal resumes a stopped campaign)");
    app.add_option("--threads", run.threads, "worker threads (0: all cores)")->check(CLI::Range(0, 4096));
    app.add_option("--max-new-samples", run.max_new, "stop after flying this many new samples (the journal keeps them)")->check(CLI::Range(0L, std::numeric_limits<long>::max()));
    app.add_flag("--no-search", no_search, "skip the worst-case search");
    app.add_flag("--quiet", run.quiet, "no progress lines");
    CLI::App* sc = app.add_subcommand("scenario", "the scenario of one sample, to replay it with hfc-fly run");
    sc->add_option("spec", one.spec, "the campaign spec")->required();
    sc->add_option("--gains", one.gains, "the gain set")->required();
    sc->add_option("--sample", one.sample, "the sample's index")->required()->check(CLI::Range(0L, std::numeric_limits<long>::max()));
    sc->add_option("--out", one.out, "the scenario file")->required();
    const char* usage = "usage: hfc-campaign SPEC --gains GAINSET --out DIR [...] | hfc-campaign scenario ...; see hfc-campaign --help\n";
    bool parsed = false;
    try {
      app.parse(argc, argv);
      parsed = true;
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == 0) rc = app.exit(e);  // --help, --version: on stdout
      else std::cerr << "hfc-campaign: " << e.what() << "\n" << usage, rc = 2;
    }
    if (parsed && !sc->parsed() && (run.spec.empty() || run.gains.empty() || run.out.empty()))
      std::cerr << "hfc-campaign: a campaign needs SPEC, --gains and --out\n" << usage, rc = 2, parsed = false;
    run.search = !no_search;
    if (parsed) rc = sc->parsed() ? scenario(one) : campaign(run, rank, ranks);
  } catch (const hfc::DesignError& e) {
    std::cerr << "hfc-campaign: error: " << e.what() << "\n";
    rc = 1, threw = true;
  } catch (const std::exception& e) {
    std::cerr << "hfc-campaign: internal error: " << e.what() << "\n";
    rc = 3, threw = true;
  }
#ifdef HFC_WITH_MPI
  // A rank that failed must not leave the others waiting in the merge.
  if (threw && ranks > 1) MPI_Abort(MPI_COMM_WORLD, rc);
  MPI_Finalize();
#endif
  return rc;
}

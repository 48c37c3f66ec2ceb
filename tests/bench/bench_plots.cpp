// Google Benchmark (plots issue): the margin report end to end (goal < 5 s), and the full flight-test figure set from 300 s
// logs at 50 Hz (the Section 5.4 circle scenario, leader and follower overlaid,
// 15 001 records each), rendered and written as PNG (goal under 2 s), and as SVG and PDF. Peer in
// the same run: encoding the same number of blank PNGs of that size (the
// share of the time that is zlib, not drawing).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "design/gain_set_export.hpp"
#include "design/html_report.hpp"
#include "flight/sil_scenario.hpp"
#include "plots/flight_figures.hpp"

namespace hfc::plots {
namespace {

std::string data(const std::string& rel) { return std::string(HFC_SOURCE_DIR) + "/data/" + rel; }

struct Logs {
  std::vector<FlightLog> logs;
  PartitionOverlay part;
};

const Logs& logs_300s() {
  static const Logs l = [] {
    const GainSetSpec spec = load_gain_set_spec(data("gainsets/flight_test_2d.json"));
    const GainSetCandidate c = build_gain_set_candidate(spec);
    ExportOptions o;
    o.created_utc = "2026-01-01T00:00:00Z";
    const flight::GainSet g = flight::parse_gain_set(gain_set_document(spec, c, check_gain_set_candidate(c, o), o), "bench").get();
    flight::Scenario s = flight::load_scenario(data("scenarios/section54_circle.json")).get();
    s.duration_s = 300;
    const std::string dir = (std::filesystem::temp_directory_path() / "bench_plots").string();
    flight::run_scenario(s, g, dir);
    Logs r;
    r.logs = {read_flight_log(dir + "/follower.log"), read_flight_log(dir + "/leader.log")};
    const auto& f = *g.vehicle("follower")->formation;
    r.part = partition_overlay(f);
    return r;
  }();
  return l;
}

// Arg: 0 the PNGs alone (the raster back end), 1 the SVGs and PDFs alone (the vector back end).
void BM_FlightFigureSet300s(benchmark::State& st) {
  const Logs& l = logs_300s();
  const std::string dir = (std::filesystem::temp_directory_path() / "bench_plots" / "fig").string();
  const FigureFormats formats = st.range(0) == 0 ? FigureFormats{true, false, false} : FigureFormats{false, true, true};
  std::size_t n = 0;
  for (auto _ : st) n = flight_figures(l.logs, l.part, dir, 1200, 800, formats).size();
  st.counters["files"] = static_cast<double>(n);
  st.counters["records_per_log"] = static_cast<double>(l.logs[0].rows());
}
BENCHMARK(BM_FlightFigureSet300s)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_BlankPngPeer(benchmark::State& st) {
  const std::size_t n = flight_figure_set(logs_300s().logs, logs_300s().part).size();
  const cv::Mat blank(800, 1200, CV_8UC3, cv::Scalar(255, 255, 255));
  const std::string file = (std::filesystem::temp_directory_path() / "bench_plots" / "blank.png").string();
  for (auto _ : st)
    for (std::size_t i = 0; i < n; ++i) cv::imwrite(file, blank);
}
BENCHMARK(BM_BlankPngPeer)->Unit(benchmark::kMillisecond);

// The stability-margin report end to end for the default gain-set spec: the
// design, the formation abstraction and supervisors, the checks, the figures and
// the page (goal under 5 s); peer: the Chapter 2 design alone.
void BM_MarginReport(benchmark::State& st) {
  const GainSetSpec spec = load_gain_set_spec(data("gainsets/flight_test_2d.json"));
  const std::string dir = (std::filesystem::temp_directory_path() / "bench_plots" / "report").string();
  for (auto _ : st) {
    const GainSetCandidate c = build_gain_set_candidate(spec);
    benchmark::DoNotOptimize(write_html_report(spec, c, check_gain_set_candidate(c, {}), dir).html.size());
  }
}
BENCHMARK(BM_MarginReport)->Unit(benchmark::kMillisecond)->Iterations(3);

// The report on an exported gain-set file: load and verify, recompute the
// loops, every figure (formation fields, automata via Graphviz) and the page.
void BM_GainSetFileReport(benchmark::State& st) {
  const GainSetSpec spec = load_gain_set_spec(data("gainsets/flight_test_2d.json"));
  const std::string dir = (std::filesystem::temp_directory_path() / "bench_plots" / "file_report").string();
  std::filesystem::create_directories(dir);
  const GainSetCandidate c = build_gain_set_candidate(spec);
  const std::string file = dir + "/gains.json";
  if (!export_gain_set(spec, c, file, {}).written) {
    st.SkipWithError("the gain set was not exported");
    return;
  }
  for (auto _ : st) benchmark::DoNotOptimize(write_gain_set_file_report(file, dir).html.size());
}
BENCHMARK(BM_GainSetFileReport)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Chapter2DesignOnly(benchmark::State& st) {
  const DesignSpec spec = load_design_spec(data("helion/design_spec.json"));
  const PlantModel model = load_plant_model(spec.model_file);
  for (auto _ : st) benchmark::DoNotOptimize(run_design(spec, model).subsystems.size());
}
BENCHMARK(BM_Chapter2DesignOnly)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace hfc::plots

BENCHMARK_MAIN();

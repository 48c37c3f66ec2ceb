// Campaign throughput (docs/benchmarks.md, issue 16's goal: a 120 s Section 5.4
// line sample at >= 2000x real time per core, parallel efficiency >= 90 % at 2
// threads). Side by side in one run: one sample flown alone (the per-core
// figure), and batches of 8 samples on 1 and on 2 threads.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "design/campaign.hpp"

namespace {

using namespace hfc::campaign;

const CampaignSpec& spec() {
  static const CampaignSpec c = load_campaign_spec(std::string(HFC_SOURCE_DIR) + "/data/campaigns/section54_line.json");
  return c;
}
const hfc::flight::GainSet& gains() {
  static const hfc::flight::GainSet g = hfc::flight::load_gain_set(std::string(HFC_TEST_GAINSET_DIR) + "/flight_test_2d.json").get();
  return g;
}

void BM_CampaignSample(benchmark::State& state) {
  long i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(fly_point(spec(), gains(), monte_carlo_point(spec(), i++ % 200)));
  state.counters["x_real_time"] = benchmark::Counter(120.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CampaignSample)->Unit(benchmark::kMillisecond)->UseRealTime();

// 8 samples per iteration, each iteration in a fresh journal folder.
void BM_Campaign8(benchmark::State& state) {
  CampaignSpec c = spec();
  c.samples_per_scenario = 8;
  const auto base = std::filesystem::temp_directory_path() / ("bench_campaign_" + std::to_string(::getpid()));
  long run = 0;
  for (auto _ : state) {
    CampaignOptions o;
    o.threads = static_cast<int>(state.range(0));
    o.out_dir = (base / std::to_string(run++)).string();
    benchmark::DoNotOptimize(run_campaign(c, gains(), o));
  }
  std::filesystem::remove_all(base);
  state.counters["samples_per_s"] = benchmark::Counter(8.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Campaign8)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

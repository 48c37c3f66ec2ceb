#pragma once
// The campaign's page for people (docs/campaign.md "Report"): DIR/report.html
// with its figures embedded (DIR/figures/*.png): the summary and verdict, a
// histogram of the time to ring 1, the CDF of the worst true separation, the
// followers' start map coloured by outcome (when the start is uncertain) and
// the worst samples' tracks relative to the leader, flown again with telemetry
// (DIR/worst/logs_<index>/).
#include <optional>
#include <string>

#include "design/campaign.hpp"
#include "design/html_report.hpp"

namespace hfc::campaign {

/// The campaign section of the gain-set file report (`hfc-design report GAINSET
/// --campaign DIR`), from a finished campaign's folder: its summary and figures.
/// Throws DesignError unless DIR's campaign flew `set`: the same digest, or the
/// set's own gate check citing that campaign's digest and the flown set's.
std::string campaign_section_html(const std::string& campaign_dir, const flight::GainSet& set);

/// DIR/report.html and its figures; the worst-case search section comes from
/// DIR/campaign.json (write_results), so the report shows what was recorded.
ReportFiles write_campaign_report(const CampaignSpec& c, const flight::GainSet& g, const CampaignResult& r, const Aggregate& a,
                                  const std::string& dir);

}  // namespace hfc::campaign

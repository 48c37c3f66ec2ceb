#include "design/html_page.hpp"

#include <filesystem>

#include "common/packed_array.hpp"
#include "common/read_file.hpp"
#include "common/run_program.hpp"
#include "synthesis/state_space.hpp"

namespace hfc::html {

namespace {

std::string base64_file(const std::string& path) {
  const auto d = common::read_file(path);
  if (!d) throw DesignError(path + ": cannot read the figure to embed it");
  return common::base64(d->data(), d->size());
}

}  // namespace

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string figure(const std::string& path, const std::string& caption) {
  // The SVG where one was written beside the PNG: an <img> is its own document,
  // so the ids cairo and Graphviz give their glyphs and clips cannot collide.
  const std::filesystem::path svg = std::filesystem::path(path).replace_extension(".svg");
  const bool vector = std::filesystem::exists(svg);
  return "<figure><img alt=\"" + escape(caption) + "\" src=\"data:image/" + (vector ? "svg+xml" : "png") + ";base64," +
         base64_file(vector ? svg.string() : path) + "\"><figcaption>" + escape(caption) + "</figcaption></figure>\n";
}

void print_to_pdf(const std::string& html_file, const std::string& pdf_file) {
  namespace fs = std::filesystem;
  const fs::path html = fs::absolute(html_file), tmp = pdf_file + ".tmp.pdf", err = pdf_file + ".tmp.err";
  // A profile of its own: parallel prints must not share (and lock) the user's.
  const fs::path profile = pdf_file + ".tmp.profile";
  const int rc = common::run_program({"timeout", "120", "chromium", "--headless", "--no-sandbox", "--disable-gpu", "--no-pdf-header-footer",
                                      "--user-data-dir=" + profile.string(), "--virtual-time-budget=5000", "--print-to-pdf=" + tmp.string(),
                                      "file://" + html.string()},
                                     err.string());
  const std::string complaint = common::read_file(err.string()).value_or("");
  std::error_code ec;
  fs::remove_all(profile, ec);
  fs::remove(err, ec);
  const bool written = rc == 0 && fs::exists(tmp) && fs::file_size(tmp, ec) > 0;
  if (!written || std::rename(tmp.c_str(), pdf_file.c_str()) != 0) {
    fs::remove(tmp, ec);
    throw DesignError(pdf_file + ": Chromium did not print " + html.string() +
                      (rc == -1    ? std::string(" (timeout or chromium not found; scripts/install-deps.sh installs chromium)")
                       : rc == 124 ? std::string(" within 120 s")
                                   : " (exit status " + std::to_string(rc) + "): " + complaint.substr(0, 400)));
  }
}

std::string page_begin(const std::string& title) {
  return R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>)" + escape(title) + R"(</title>
<style>
body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em;color:#222}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.2em .5em;text-align:left}
table.m td{text-align:right;font-family:monospace}
.pass{color:#176117}.fail{color:#a11;font-weight:bold}
figure{margin:1em 0}figure img{max-width:100%;height:auto}figcaption{font-size:.9em;color:#444}
@page{size:A4;margin:15mm}@media print{figure,table{break-inside:avoid}}
</style>
<script>window.hfcErrors=[];window.addEventListener('error',function(e){window.hfcErrors.push(String(e.message||e))});</script>
</head><body>
)";
}

// The browser test reads these attributes (tests/design/test_html_report.cpp).
std::string page_end() {
  return R"(<script>window.addEventListener('load',function(){var imgs=Array.prototype.slice.call(document.images);
var broken=imgs.filter(function(i){return !i.complete||i.naturalWidth===0}).length;
document.body.setAttribute('data-images',imgs.length);document.body.setAttribute('data-broken',broken);
document.body.setAttribute('data-errors',window.hfcErrors.length);});</script>
</body></html>
)";
}

}  // namespace hfc::html

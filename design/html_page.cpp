#include "design/html_page.hpp"

#include "common/packed_array.hpp"
#include "common/read_file.hpp"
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
  return "<figure><img alt=\"" + escape(caption) + "\" src=\"data:image/png;base64," + base64_file(path) + "\"><figcaption>" +
         escape(caption) + "</figcaption></figure>\n";
}

std::string page_begin(const std::string& title) {
  return R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>)" + escape(title) + R"(</title>
<style>
body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em;color:#222}
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:.2em .5em;text-align:left}
table.m td{text-align:right;font-family:monospace}
.pass{color:#176117}.fail{color:#a11;font-weight:bold}
figure{display:inline-block;margin:.5em}figure img{max-width:520px}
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

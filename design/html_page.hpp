#pragma once
// The parts every hfc HTML page shares (the design report, the gain-set file
// report, the campaign report): one style, figures embedded as data URIs, and
// the load-time attributes the browser test reads (data-images, data-broken,
// data-errors on <body>).
#include <string>

namespace hfc::html {

/// Text for HTML: & < > " escaped.
std::string escape(const std::string& s);
/// <figure> with the PNG at `path` embedded (base64); throws DesignError if it cannot be read.
std::string figure(const std::string& path, const std::string& caption);
std::string page_begin(const std::string& title);
std::string page_end();

}  // namespace hfc::html

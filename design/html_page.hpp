#pragma once
// The parts every hfc HTML page shares (the design report, the gain-set file
// report, the campaign report): one style, figures embedded as data URIs (SVG where written), and
// the load-time attributes the browser test reads (data-images, data-broken,
// data-errors on <body>).
#include <string>

namespace hfc::html {

/// Text for HTML: & < > " escaped.
std::string escape(const std::string& s);
/// <figure> with the figure at `path` (a PNG) embedded in base64: its SVG
/// sibling (same stem) where one was written, else the PNG; throws DesignError
/// if it cannot be read.
std::string figure(const std::string& path, const std::string& caption);
std::string page_begin(const std::string& title);
std::string page_end();

/// The page at `html_file` printed to one PDF (`pdf_file`, written atomically)
/// by headless Chromium (--print-to-pdf, A4, backgrounds kept, no header or
/// footer), within two minutes. Throws DesignError naming the file and
/// Chromium's complaint; nothing is left at `pdf_file` on failure.
void print_to_pdf(const std::string& html_file, const std::string& pdf_file);

}  // namespace hfc::html

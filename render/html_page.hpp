#pragma once
// A static HTML page built from headings, paragraphs, tables and figures:
// what the run reports are written with (one page, relative links, no
// scripts, styles inline), so every scene's report looks the same.
#include <fmt/format.h>

#include <cctype>
#include <string>
#include <vector>

namespace mixstress::render {

// How every page begins: what tells a report of ours (which a new run may
// replace) from a file that is not.
inline constexpr const char* kHtmlPageHead = "<!DOCTYPE html>\n<html lang=\"en\">\n<!-- written by mixstress -->\n";

inline std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A relative path as a link: every byte but the unreserved ones and '/'
// percent-encoded ('#', '?', '%', ' ' would end or change the path), and
// "./" before a first segment with ':' (else read as a URL scheme).
inline std::string url_path(const std::string& path) {
  std::string out;
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~' || c == '/') out += char(c);
    else out += fmt::format("%{:02X}", c);
  }
  const std::size_t colon = path.find(':'), slash = path.find('/');
  if (colon != std::string::npos && (slash == std::string::npos || colon < slash)) out = "./" + out;
  return out;
}

class HtmlPage {
 public:
  explicit HtmlPage(std::string title) : title_(std::move(title)) {}

  void heading(const std::string& text, int level = 2) {
    // (appended piece by piece: GCC 12 warns falsely on "literal" + std::string&&, -Wrestrict)
    const std::string h = std::to_string(level);
    body_.append("<h")
        .append(h)
        .append(" id=\"")
        .append(anchor(text))
        .append("\">")
        .append(html_escape(text))
        .append("</h")
        .append(h)
        .append(">\n");
  }
  void paragraph(const std::string& text, const std::string& css_class = "") {
    body_ += (css_class.empty() ? "<p>" : "<p class=\"" + css_class + "\">") + html_escape(text) + "</p>\n";
  }
  void list(const std::vector<std::string>& items, const std::string& css_class = "") {
    if (items.empty()) return;
    body_ += css_class.empty() ? "<ul>\n" : "<ul class=\"" + css_class + "\">\n";
    for (const auto& i : items) body_ += "<li>" + html_escape(i) + "</li>\n";
    body_ += "</ul>\n";
  }
  void preformatted(const std::string& text) { body_.append("<pre>").append(html_escape(text)).append("</pre>\n"); }
  // First column left-aligned (names), the others right-aligned (numbers).
  // An empty header: no header row. css_class "text" left-aligns every column.
  void table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows, const std::string& caption = "",
             const std::string& css_class = "") {
    body_ += css_class.empty() ? "<table>\n" : "<table class=\"" + css_class + "\">\n";
    if (!caption.empty()) body_ += "<caption>" + html_escape(caption) + "</caption>\n";
    if (!header.empty()) {
      body_ += "<tr>";
      for (const auto& h : header) body_ += "<th>" + html_escape(h) + "</th>";
      body_ += "</tr>\n";
    }
    for (const auto& r : rows) {
      body_ += "<tr>";
      for (const auto& c : r) body_ += "<td>" + html_escape(c) + "</td>";
      body_ += "</tr>\n";
    }
    body_ += "</table>\n";
  }
  // Figures in a row of the given width each [px]; each links to its picture.
  struct Figure {
    std::string src, caption;  // src relative to the page
  };
  void figures(const std::vector<Figure>& figs, int width_px = 480) {
    if (figs.empty()) return;
    body_ += "<div class=\"figures\">\n";
    for (const auto& f : figs)
      body_ += "<figure><a href=\"" + url_path(f.src) + "\"><img src=\"" + url_path(f.src) + "\" width=\"" + std::to_string(width_px) +
               "\" alt=\"" + html_escape(f.caption) + "\"></a><figcaption>" + html_escape(f.caption) + "</figcaption></figure>\n";
    body_ += "</div>\n";
  }

  // A heading's id, to link to: its words in lower case joined by '-'
  // ("The run" -> "the-run"), up to a ':'.
  static std::string anchor(const std::string& text) {
    std::string id;
    for (char c : text.substr(0, text.find(':'))) {
      if (std::isalnum(static_cast<unsigned char>(c))) id += char(std::tolower(static_cast<unsigned char>(c)));
      else if (!id.empty() && id.back() != '-') id += '-';
    }
    while (!id.empty() && id.back() == '-') id.pop_back();
    return id;
  }

  std::string str() const {
    return std::string(kHtmlPageHead) + "<head>\n<meta charset=\"utf-8\">\n<title>" + html_escape(title_) + "</title>\n<style>\n" +
           "body { font-family: sans-serif; max-width: 1500px; margin: 1em auto; padding: 0 1em; color: #222; }\n"
           "h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; margin-top: 1.6em; }\n"
           "table { border-collapse: collapse; margin: 0.6em 0; } caption { text-align: left; font-style: italic; }\n"
           "td, th { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: right; }\n"
           "td:first-child, th:first-child { text-align: left; } th { background: #f0f0f0; }\n"
           "table.text td, table.text th { text-align: left; }\n"
           ".answer { font-size: 1.3em; } .warning { color: #a00; }\n"
           ".figures { display: flex; flex-wrap: wrap; gap: 1em; } figure { margin: 0; }\n"
           "figcaption { font-size: 0.9em; max-width: 480px; }\n</style>\n</head>\n<body>\n<h1>" +
           html_escape(title_) + "</h1>\n" + body_ + "</body>\n</html>\n";
  }

 private:
  std::string title_, body_;
};

}  // namespace mixstress::render

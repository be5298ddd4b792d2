#include "montecarlo/report_doc.hpp"

#include <algorithm>

#include "base/format.hpp"

namespace tra::montecarlo {

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string HtmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// The inline Markdown the report uses (`code`, **bold**, *italic*) as HTML.
std::string InlineHtml(const std::string& md) {
  const std::string s = HtmlEscape(md);
  std::string out;
  bool code = false, bold = false, italic = false;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '`') {
      out += code ? "</code>" : "<code>";
      code = !code;
    } else if (!code && s.compare(i, 2, "**") == 0) {
      out += bold ? "</strong>" : "<strong>";
      bold = !bold;
      ++i;
    } else if (!code && s[i] == '*' && i + 1 < s.size() && (italic || s[i + 1] != ' ')) {
      out += italic ? "</em>" : "<em>";
      italic = !italic;
    } else {
      out += s[i];
    }
  }
  return out;
}

namespace {

// `html` with a line-break opportunity (<wbr>) after every underscore.
std::string BreakAfterUnderscores(const std::string& html) {
  std::string out;
  for (char c : html) {
    out += c;
    if (c == '_') out += "<wbr>";
  }
  return out;
}

}  // namespace

void Doc::Heading(int level, const std::string& text) {
  md_ += std::string(static_cast<size_t>(level), '#') + " " + text + "\n\n";
  html_ += "<h" + std::to_string(level) + ">" + InlineHtml(text) + "</h" + std::to_string(level) + ">\n";
}
void Doc::Paragraph(const std::string& text) {
  md_ += text + "\n\n";
  html_ += "<p>" + InlineHtml(text) + "</p>\n";
}
void Doc::List(const std::vector<std::string>& items) {
  html_ += "<ul>\n";
  for (const auto& item : items) {
    md_ += "- " + item + "\n";
    html_ += "<li>" + InlineHtml(item) + "</li>\n";
  }
  md_ += "\n";
  html_ += "</ul>\n";
}
void Doc::Code(const std::string& text) {
  md_ += "```sh\n" + text + "\n```\n\n";
  html_ += "<pre><code>" + HtmlEscape(text) + "</code></pre>\n";
}
void Doc::Table(const std::vector<std::string>& header, const std::string& align,
           const std::vector<std::vector<std::string>>& rows) {
  md_ += MarkdownTable(header, align, rows) + "\n";
  html_ += "<table>\n<tr>";
  // A header may break after an underscore (`saturated_fraction`), so that
  // a column is as narrow as its numbers, not as its name.
  for (size_t i = 0; i < header.size(); ++i) html_ += "<th>" + BreakAfterUnderscores(InlineHtml(header[i])) + "</th>";
  html_ += "</tr>\n";
  for (const auto& row : rows) {
    html_ += "<tr>";
    for (size_t i = 0; i < row.size(); ++i) {
      const char a = i < align.size() ? align[i] : 'l';
      html_ += std::string("<td class=\"") + (a == 'r' ? "r" : (a == 'c' ? "c" : "l")) + "\">" + InlineHtml(row[i]) +
               "</td>";
    }
    html_ += "</tr>\n";
  }
  html_ += "</table>\n";
}
void Doc::Figure(const std::string& relative_png, const std::string& png_bytes, const std::string& caption) {
  // Alt text: the caption's first sentence, without Markdown.
  std::string alt = caption.substr(0, caption.find(". "));
  alt.erase(std::remove(alt.begin(), alt.end(), '`'), alt.end());
  if (!alt.empty() && alt.back() == '.') alt.pop_back();
  md_ += "![" + alt + "](" + relative_png + ")\n\n*" + caption + "*\n\n";
  html_ += "<figure><img alt=\"" + HtmlEscape(alt) + "\" src=\"data:image/png;base64," + Base64(png_bytes) +
           "\"><figcaption>" + InlineHtml(caption) + "</figcaption></figure>\n";
}
std::string Doc::Html(const std::string& title) const {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + HtmlEscape(title) +
         "</title>\n<style>\n"
         "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;"
         "line-height:1.45;color:#222}\n"
         "table{border-collapse:collapse;margin:0.6em 0 1.2em 0;font-size:0.92em}\n"
         "th,td{border:1px solid #bbb;padding:0.2em 0.55em}th{background:#eee}\n"
         "td.r{text-align:right;font-variant-numeric:tabular-nums}td.c{text-align:center}\n"
         "code{background:#f3f3f3;padding:0 0.2em}pre{background:#f3f3f3;padding:0.6em;overflow-x:auto}\n"
         "figure{margin:1.2em 0}img{max-width:100%}figcaption{font-style:italic;font-size:0.92em}\n"
         "</style>\n</head>\n<body>\n" + html_ + "</body>\n</html>\n";
}

}  // namespace tra::montecarlo

// The document of a Monte Carlo report, written as Markdown (report.md) and
// as self-contained HTML (report.html, figures embedded as PNG data) at once.
#pragma once

#include <string>
#include <vector>

namespace tra::montecarlo {

/// RFC 4648 base64 of `bytes` (with padding).
std::string Base64(const std::string& bytes);

/// `&`, `<`, `>` and `"` as HTML entities.
std::string HtmlEscape(const std::string& text);

/// The inline Markdown the report uses (`code`, **bold**, *italic*) as HTML.
std::string InlineHtml(const std::string& markdown);

class Doc {
 public:
  void Heading(int level, const std::string& text);
  void Paragraph(const std::string& text);
  void List(const std::vector<std::string>& items);
  void Code(const std::string& text);
  /// `align`: one of 'l', 'r', 'c' per column.
  void Table(const std::vector<std::string>& header, const std::string& align,
             const std::vector<std::vector<std::string>>& rows);
  /// A PNG figure: linked in Markdown, embedded in HTML; its alt text is the caption's first sentence.
  void Figure(const std::string& relative_png, const std::string& png_bytes, const std::string& caption);

  const std::string& markdown() const { return md_; }
  /// The whole HTML page with its style sheet.
  std::string Html(const std::string& title) const;

 private:
  std::string md_, html_;
};

}  // namespace tra::montecarlo

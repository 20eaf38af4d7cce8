// Small helpers for line-oriented text formats (BVH, ASF/AMC, CSV): lines with 1-based numbers,
// whitespace tokens, strict number parsing (no NaN/Inf, no trailing garbage).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace mojo::engine {

// Iterates over the lines of a text held in memory; accepts LF, CRLF and lone CR endings.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  // Sets *line to the next line without its ending; false at the end of the text.
  bool next(std::string_view* line);
  // 1-based number of the line last returned (0 before the first).
  long lineNumber() const { return line_number_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  long line_number_ = 0;
};

// Whitespace-separated tokens read across lines, each with its line number.
class TokenStream {
 public:
  explicit TokenStream(LineReader* lines) : lines_(lines) {}

  // Next token; false at the end of the text.
  bool next(std::string_view* token);
  bool peek(std::string_view* token);
  // Line of the token last returned or peeked.
  long lineNumber() const { return line_; }
  // Drops the tokens left on the current line; the LineReader continues at the next line.
  void dropRestOfLine() { tokens_.clear(), index_ = 0; }

 private:
  bool fill();
  LineReader* lines_;
  std::vector<std::string_view> tokens_;
  std::size_t index_ = 0;
  long line_ = 0;
};

// Appends the whitespace-separated tokens of `line` to *tokens (cleared first).
void splitWhitespace(std::string_view line, std::vector<std::string_view>* tokens);
// Splits one CSV line with double quotes ("a,""b"",c") into fields.
std::vector<std::string> splitCsvLine(std::string_view line);

// Strict parsers: the whole token must be a finite number.
bool parseDouble(std::string_view token, double* out);
bool parseLong(std::string_view token, long* out);

std::string toLower(std::string_view s);
std::string_view trim(std::string_view s);
bool startsWith(std::string_view s, std::string_view prefix);
bool iequals(std::string_view a, std::string_view b);
// Quotes a token for an error message, shortened to 40 characters.
std::string quoteToken(std::string_view token);

}  // namespace mojo::engine

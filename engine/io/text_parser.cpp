#include "engine/io/text_parser.h"

#include <cctype>
#include <charconv>
#include <cmath>

namespace mojo::engine {

bool LineReader::next(std::string_view* line) {
  if (pos_ >= text_.size()) return false;
  std::size_t end = pos_;
  while (end < text_.size() && text_[end] != '\n' && text_[end] != '\r') ++end;
  *line = text_.substr(pos_, end - pos_);
  if (end < text_.size()) {
    bool crlf = text_[end] == '\r' && end + 1 < text_.size() && text_[end + 1] == '\n';
    end += crlf ? 2 : 1;
  }
  pos_ = end;
  ++line_number_;
  return true;
}

bool TokenStream::fill() {
  while (index_ >= tokens_.size()) {
    std::string_view line;
    if (!lines_->next(&line)) return false;
    splitWhitespace(line, &tokens_);
    index_ = 0;
    line_ = lines_->lineNumber();
  }
  return true;
}

bool TokenStream::next(std::string_view* token) {
  if (!fill()) return false;
  *token = tokens_[index_++];
  return true;
}

bool TokenStream::peek(std::string_view* token) {
  if (!fill()) return false;
  *token = tokens_[index_];
  return true;
}

void splitWhitespace(std::string_view line, std::vector<std::string_view>* tokens) {
  tokens->clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) tokens->push_back(line.substr(start, i - start));
  }
}

std::vector<std::string> splitCsvLine(std::string_view line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

bool parseDouble(std::string_view token, double* out) {
  if (token.empty()) return false;
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  if (*begin == '+') ++begin;  // from_chars rejects a leading '+'
  if (begin == end) return false;
  // from_chars accepts "nan"/"inf": only digits, sign, point and exponent are numbers here.
  for (const char* p = begin; p != end; ++p) {
    char c = *p;
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.' ||
          c == 'e' || c == 'E')) {
      return false;
    }
  }
  double value = 0;
  auto result = std::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end || !std::isfinite(value)) return false;
  *out = value;
  return true;
}

bool parseLong(std::string_view token, long* out) {
  if (token.empty()) return false;
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  if (*begin == '+') ++begin;
  long value = 0;
  auto result = std::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end) return false;
  *out = value;
  return true;
}

std::string toLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

bool startsWith(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

std::string quoteToken(std::string_view token) {
  std::string s;
  for (char c : token.substr(0, 40)) {
    s += (std::isprint(static_cast<unsigned char>(c)) ? c : '?');
  }
  if (token.size() > 40) s += "...";
  return "'" + s + "'";
}

}  // namespace mojo::engine

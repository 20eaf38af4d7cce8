#include "engine/io/csv_table.h"

#include "engine/io/file_io.h"
#include "engine/io/text_parser.h"

namespace mojo::engine {

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (trim(header[i]) == name) return static_cast<int>(i);
  }
  return -1;
}

Expected<CsvTable> parseCsv(const std::string& text, const std::string& name) {
  CsvTable table;
  LineReader lines(text);
  std::string_view line;
  if (!lines.next(&line)) return fileError(name, 0, "empty CSV file (expected a header row)");
  table.header = splitCsvLine(line);
  while (lines.next(&line)) {
    if (trim(line).empty()) continue;
    auto fields = splitCsvLine(line);
    if (fields.size() > table.header.size()) {
      return fileError(name, lines.lineNumber(),
                       std::to_string(fields.size()) + " fields, the header has " +
                           std::to_string(table.header.size()));
    }
    fields.resize(table.header.size());
    table.rows.push_back(std::move(fields));
  }
  return table;
}

Expected<CsvTable> readCsv(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readFile(path));
  return parseCsv(text, path);
}

}  // namespace mojo::engine

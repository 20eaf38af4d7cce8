// A CSV file with a header row (MANIFEST.csv, the CMU trial index): fields with double quotes,
// rows shorter than the header padded with empty fields.
#pragma once

#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // each has header.size() fields

  // Index of the column named `name` (surrounding spaces ignored), or -1.
  int column(const std::string& name) const;
};

Expected<CsvTable> parseCsv(const std::string& text, const std::string& name);
Expected<CsvTable> readCsv(const std::string& path);  // gzip-transparent

}  // namespace mojo::engine

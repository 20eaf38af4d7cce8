#include "model/training_log.h"

#include <algorithm>
#include <cstdio>

#include "engine/export/svg_plot.h"
#include "engine/io/file_io.h"

namespace mojo::model {

void writeTrainingLog(const std::string& dir,
                      const std::vector<std::map<std::string, double>>& rows) {
  if (rows.empty()) return;
  std::vector<std::string> cols;
  for (const auto& r : rows)
    for (const auto& [k, v] : r)
      if (std::find(cols.begin(), cols.end(), k) == cols.end()) cols.push_back(k);
  std::sort(cols.begin(), cols.end(), [](const std::string& a, const std::string& b) {
    auto rank = [](const std::string& s) {
      return s == "epoch" ? 0 : s == "step" ? 1 : s == "lr" ? 2 : 3;
    };
    return rank(a) != rank(b) ? rank(a) < rank(b) : a < b;
  });
  std::string csv;
  for (std::size_t i = 0; i < cols.size(); ++i) csv += (i ? "," : "") + cols[i];
  csv += "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < cols.size(); ++i) {
      if (i) csv += ",";
      auto it = r.find(cols[i]);
      if (it != r.end()) {
        char b[32];
        std::snprintf(b, sizeof b, "%.8g", it->second);
        csv += b;
      }
    }
    csv += "\n";
  }
  (void)engine::writeFileAtomic(dir + "/log.csv", csv);
  std::vector<engine::PlotSeries> series;
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  int ci = 0;
  for (const auto& k : cols) {
    if (k.rfind("train_", 0) != 0 && k != "val_loss") continue;
    engine::PlotSeries s;
    s.name = k;
    s.color = colors[ci++ % 6];
    for (const auto& r : rows) {
      auto it = r.find(k);
      if (it != r.end()) s.x.push_back(r.at("epoch")), s.y.push_back(it->second);
    }
    series.push_back(s);
  }
  engine::PlotOptions po;
  po.title = "training (" + dir + ")";
  po.x_label = "epoch";
  po.y_label = "loss terms (log scale)";
  po.log_y = true;
  (void)engine::writeFileAtomic(dir + "/loss.svg", engine::svgLinePlot(series, po));
}

}  // namespace mojo::model

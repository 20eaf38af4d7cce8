// A small SVG line plot (training curves): axes with ticks, one polyline per series, a legend.
// Optional logarithmic y axis. Non-finite points are left out.
#pragma once

#include <string>
#include <vector>

namespace mojo::engine {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
  std::string color = "#1f77b4";
};

struct PlotOptions {
  std::string title, x_label, y_label;
  bool log_y = false;
  int width = 720, height = 420;  // pixels
};

std::string svgLinePlot(const std::vector<PlotSeries>& series, const PlotOptions& options);

}  // namespace mojo::engine

// Time-to-quality figure (reports/quality_plot.h).
#include "reports/quality_plot.h"

#include "reports/plot.h"

namespace gear::reports {

void write_quality_plot(const std::vector<QualityCurve>& curves, const std::string& path) {
  cv::Mat img = plot::figure(1000, 640);
  plot::Axes ax;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    std::vector<double> y;
    for (double s : curves[i].mean_success) y.push_back(100 * s);
    ax.line(curves[i].wall_s, y, {plot::palette(static_cast<int>(i)), 2, plot::LineStyle::solid, plot::Marker::circle},
            curves[i].label);
  }
  ax.title("Time to quality: mean success rate of policy snapshots");
  ax.xlabel("training wall time (s)");
  ax.ylabel("mean success rate (%)");
  ax.ylim(0, 100);
  ax.legend(plot::Corner::bottom_right);
  ax.draw(img, cv::Rect(0, 0, img.cols, img.rows));
  plot::save_png(img, path);
}

}  // namespace gear::reports

// plots/table1_success.png (reports/table1_seeds.h): success rate per task for every
// variant, ours as a bar at the mean over seeds with its 95 % interval, the paper's beside
// it in gray; variants are numbered on the x axis and named in the key below.
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

#include "reports/plot.h"
#include "reports/table1_seeds.h"

namespace gear::reports {

std::string table1_chart_png(const Table1& t, const PaperTable* paper) {
  const int w = 1400, h = 1000, key_h = 40 + 22 * static_cast<int>((t.variants.size() + 2) / 3);
  cv::Mat img = plot::figure(w, h + key_h);
  plot::suptitle(img, "Success rate per task: ours (mean, 95 % interval over seeds) and the paper's");
  const int pw = w / 2, ph = (h - 40) / 2;
  for (harness::Task k : harness::kAllTasks) {
    const int ki = static_cast<int>(k);
    plot::Axes ax;
    bool ours_labelled = false, paper_labelled = false;
    for (std::size_t i = 0; i < t.variants.size(); ++i) {
      const VariantSeeds& v = t.variants[i];
      const double x = static_cast<double>(i + 1);
      if (const metrics::SeedAggregate* a = v.find(k, metrics::Split::all)) {
        const metrics::MeanCI& m = a->success_rate;
        ax.line({x - 0.17, x - 0.17}, {0, 100 * m.mean}, {plot::palette(0), 14}, ours_labelled ? "" : "ours");
        ours_labelled = true;
        if (m.n >= 2) ax.errorbar({x - 0.17}, {100 * m.mean}, {100 * m.lo}, {100 * m.hi}, {plot::kBlack, 2});
      }
      const PaperRow* p = paper ? paper->find(v.variant) : nullptr;
      if (p && p->task[ki].present) {
        ax.line({x + 0.17, x + 0.17}, {0, p->task[ki].success_pct}, {plot::kGray, 14}, paper_labelled ? "" : "paper");
        paper_labelled = true;
      }
    }
    ax.title(std::string(harness::to_string(k)));
    ax.xlabel("variant (key below)");
    ax.ylabel("success rate (%)");
    ax.xlim(0.3, static_cast<double>(t.variants.size()) + 0.7);
    ax.ylim(0, 105);
    ax.legend(plot::Corner::bottom_left);
    ax.draw(img, cv::Rect((ki % 2) * pw, 40 + (ki / 2) * ph, pw, ph));
  }
  for (std::size_t i = 0; i < t.variants.size(); ++i) {
    const int col = static_cast<int>(i % 3), row = static_cast<int>(i / 3);
    const std::size_t n = t.variants[i].seeds.size();
    plot::text(img, std::to_string(i + 1) + "  " + t.variants[i].variant + " (" + std::to_string(n) +
                        (n == 1 ? " seed)" : " seeds)"),
               {60 + col * 440, h + 30 + row * 22}, 0.55);
  }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) throw std::runtime_error("table1 chart: cannot encode PNG");
  return std::string(png.begin(), png.end());
}

}  // namespace gear::reports

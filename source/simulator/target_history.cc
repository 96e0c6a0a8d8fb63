#include "target_history.h"

#include <meshtie/base/format.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace meshtie
{
  std::string
  history_svg(const std::vector<HistoryRow> &rows,
              const double                   target,
              const std::string             &quantity)
  {
    const double W = 640, H = 420, L = 80, R = 20, T = 40, B = 60;
    double       x0 = 1e300, x1 = 0, y0 = target, y1 = target;
    for (const auto &r : rows)
      {
        x0 = std::min(x0, double(r.dofs));
        x1 = std::max(x1, double(r.dofs));
        for (const double v : {r.estimate, r.true_error, r.raw})
          if (v > 0)
            {
              y0 = std::min(y0, v);
              y1 = std::max(y1, v);
            }
      }
    const double lx0 = std::floor(std::log10(std::max(x0, 1.))),
                 lx1 =
                   std::max(lx0 + 1, std::ceil(std::log10(std::max(x1, 1.))));
    const double ly0 = std::floor(std::log10(y0)),
                 ly1 = std::max(ly0 + 1, std::ceil(std::log10(y1)));
    auto px          = [&](const double x) {
      return L + (std::log10(x) - lx0) / (lx1 - lx0) * (W - L - R);
    };
    auto py = [&](const double y) {
      return T + (ly1 - std::log10(y)) / (ly1 - ly0) * (H - T - B);
    };
    std::ostringstream o;
    o << std::setprecision(5);
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W
      << "\" height=\"" << H
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << W / 2
      << "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">"
      << "Target accuracy: relative error of the " << quantity << "</text>\n";
    for (int e = int(lx0); e <= int(lx1); ++e)
      o << "<line x1=\"" << px(std::pow(10., e)) << "\" y1=\"" << T
        << "\" x2=\"" << px(std::pow(10., e)) << "\" y2=\"" << H - B
        << "\" stroke=\"#ddd\"/>\n<text x=\"" << px(std::pow(10., e))
        << "\" y=\"" << H - B + 16 << "\" text-anchor=\"middle\">1e" << e
        << "</text>\n";
    for (int e = int(ly0); e <= int(ly1); ++e)
      o << "<line x1=\"" << L << "\" y1=\"" << py(std::pow(10., e))
        << "\" x2=\"" << W - R << "\" y2=\"" << py(std::pow(10., e))
        << "\" stroke=\"#ddd\"/>\n<text x=\"" << L - 6 << "\" y=\""
        << py(std::pow(10., e)) + 4 << "\" text-anchor=\"end\">1e" << e
        << "</text>\n";
    o << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << W - L - R
      << "\" height=\"" << H - T - B << "\" fill=\"none\" stroke=\"black\"/>\n"
      << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 20
      << "\" text-anchor=\"middle\">DoFs</text>\n"
      << "<line x1=\"" << L << "\" y1=\"" << py(target) << "\" x2=\"" << W - R
      << "\" y2=\"" << py(target)
      << "\" stroke=\"green\" stroke-dasharray=\"6,4\"/>\n<text x=\""
      << W - R - 4 << "\" y=\"" << py(target) - 4
      << "\" text-anchor=\"end\" fill=\"green\">target " << target
      << "</text>\n";
    // 0: the estimate, 1: the true error, 2: the p-hierarchical estimate alone
    auto series = [&](const int    which,
                      const char  *colour,
                      const char  *label,
                      const double ly) {
      std::string pts;
      for (const auto &r : rows)
        {
          const double v = which == 1 ? r.true_error :
                           which == 2 ? r.raw :
                                        r.estimate;
          if (v > 0)
            {
              pts += std::to_string(px(std::max(double(r.dofs), 1.))) + "," +
                     std::to_string(py(v)) + " ";
              o << "<circle cx=\"" << px(std::max(double(r.dofs), 1.))
                << "\" cy=\"" << py(v) << "\" r=\"3.5\" fill=\"" << colour
                << "\"/>\n";
            }
        }
      if (pts.empty())
        return;
      o << "<polyline points=\"" << pts << "\" fill=\"none\" stroke=\""
        << colour << "\"" << (which == 2 ? " stroke-dasharray=\"3,3\"" : "")
        << "/>\n"
        << "<text x=\"" << L + 10 << "\" y=\"" << ly << "\" fill=\"" << colour
        << "\">" << label << "</text>\n";
    };
    // (the legend at the lower left: errors fall toward the lower right)
    series(0, "#1f77b4", "estimate (p-hierarchical, calibrated)", H - B - 40);
    series(2, "#7f7f7f", "p-hierarchical estimate alone", H - B - 24);
    series(1, "#d62728", "true error (exact answer or reference)", H - B - 8);
    o << "</svg>\n";
    return o.str();
  }

  HistoryTexts
  history_texts(const std::vector<HistoryRow> &history,
                const std::string             &quantity,
                const bool                     test_mode)
  {
    HistoryTexts texts;
    texts.table
      << "Target accuracy history (" << quantity << "):\n"
      << "  step        DoFs  enriched   cells  orders" << std::string(8, ' ')
      << (test_mode ? "" : "   wall[s]")
      << "  p-hierarch.  x calib.  estimate   true error  refinement\n";
    texts.csv
      << "step,dofs,enriched_dofs,cells,orders,wall_s,step_s,p_hierarchical,calibration,estimate,energy_estimate,true_error,refinement\n";
    for (const auto &r : history)
      {
        std::ostringstream o;
        o << "  " << std::setw(4) << r.step << "  " << std::setw(10) << r.dofs
          << "  " << std::setw(8) << r.enriched_dofs << "  " << std::setw(6)
          << r.cells << "  " << std::left << std::setw(18) << r.degrees
          << std::right;
        if (!test_mode)
          o << "  " << std::setw(8) << num(r.wall, 3);
        o << "  " << std::setw(11) << num(r.raw, 3) << "  " << std::setw(8)
          << num(r.calibration, 3) << "  " << std::setw(9) << num(r.estimate, 3)
          << "  " << std::setw(10)
          << (r.true_error >= 0 ? num(r.true_error, 3) : std::string("-"))
          << "  " << r.action;
        texts.table << o.str() << '\n';
        texts.csv << r.step << ',' << r.dofs << ',' << r.enriched_dofs << ','
                  << r.cells << ",\"" << r.degrees << "\","
                  << (test_mode ? 0. : r.wall) << ','
                  << (test_mode ? 0. : r.step_time) << ',' << r.raw << ','
                  << r.calibration << ',' << r.estimate << ','
                  << (std::isfinite(r.energy) ? num(r.energy, 6) :
                                                std::string())
                  << ','
                  << (r.true_error >= 0 ? std::to_string(r.true_error) : "")
                  << ",\"" << r.action << "\"\n";
        Json j;
        j["step"]           = r.step;
        j["dofs"]           = r.dofs;
        j["enriched_dofs"]  = r.enriched_dofs;
        j["cells"]          = r.cells;
        j["orders"]         = r.degrees;
        j["wall_time_s"]    = r.wall;
        j["estimate"]       = r.estimate;
        j["p_hierarchical"] = r.raw;
        j["calibration"]    = r.calibration;
        if (std::isfinite(r.energy))
          j["energy_estimate"] = r.energy;
        if (r.true_error >= 0)
          j["true_error"] = r.true_error;
        j["refinement"] = r.action;
        texts.json.push_back(j);
      }
    return texts;
  }
} // namespace meshtie

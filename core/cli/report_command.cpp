// `densereward report`.
#include <iostream>

#include "core/cli/commands.h"
#include "core/report/html_report.h"

namespace densereward::cli {

int report(Context&, const std::string& dataset, const std::vector<std::string>& eval_dirs,
           const std::string& out, int page_size, bool skip_damaged) {
  ReportOptions o;
  o.skip_damaged = skip_damaged;
  o.dataset = dataset;
  o.eval_dirs = eval_dirs;
  o.out = out;
  o.page_size = page_size;
  const ReportSummary s = write_report(o, [](int done, int total) {
    std::cerr << "\rreport: " << done << "/" << total << " episodes" << (done == total ? "\n" : "") << std::flush;
  });
  std::cout << "wrote " << out << "/index.html: " << s.episodes << " episodes, " << s.videos << " videos, " << s.curves
            << " curves, " << s.scorers << " scorers in " << s.seconds << " s\n";
  if (!s.skipped.empty()) std::cerr << damaged_summary(s.skipped) << "\n";
  return 0;
}

}  // namespace densereward::cli

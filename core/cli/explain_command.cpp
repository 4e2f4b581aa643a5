// `densereward explain`: the explain workflow (core/workflows/explain.h), its tables printed.
#include <iostream>

#include "core/cli/commands.h"
#include "core/workflows/explain.h"

namespace densereward::cli {

int explain(Context& ctx, const ExplainOptions& options) {
  const ExplainReport report = densereward::explain(ctx, options, [](const std::string& line) { std::cerr << line << "\n"; });
  std::cout << report.markdown << "\nwrote groups.csv and explain.md to " << options.out << "\n";
  return 0;
}

}  // namespace densereward::cli

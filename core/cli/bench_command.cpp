// `densereward bench`: the bench workflow (core/workflows/bench.h), its tables printed.
#include <iostream>

#include "core/cli/commands.h"
#include "core/workflows/bench.h"

namespace densereward::cli {

int bench(Context& ctx, const std::string& file, const BenchOptions& options) {
  const BenchReport r = densereward::bench(ctx, file, options, [](const std::string& line) { std::cerr << line << "\n"; });
  std::cout << r.text;
  if (!r.error.empty()) std::cerr << r.error << "\n";
  return r.status;
}

}  // namespace densereward::cli

// `densereward mpc`: the mpc workflow (core/workflows/mpc.h), its tables printed.
#include <iostream>

#include "core/cli/commands.h"
#include "core/workflows/mpc.h"

namespace densereward::cli {

int mpc(Context& ctx, const MpcRequest& request) {
  const MpcReport report = densereward::mpc(ctx, request, [](const std::string& line) { std::cerr << line << "\n"; });
  std::cout << report.markdown;
  if (!request.groups_file.empty())
    std::cerr << "wrote " << report.groups << " candidate groups to " << request.groups_file << "\n";
  for (const std::string& e : report.unmeasured) std::cerr << "error: " << e << "\n";
  return report.unmeasured.empty() ? 0 : 1;
}

}  // namespace densereward::cli

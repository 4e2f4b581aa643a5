// `densereward ablate CONFIG`: the learned scorer's ablations (core/workflows/ablate.h).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "core/cli/commands.h"
#include "core/workflows/ablate.h"

namespace densereward::cli {

int ablate(Context& ctx, const std::string& file) {
  const InterruptScope interrupt;
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  const Ablation a = densereward::ablate(ctx, file, [&](const Progress& p) {
    if (tty) std::fprintf(stderr, "\r%d/%d episodes, %d rejected   ", p.accepted, p.target, p.rejected);
  });
  if (tty) std::fprintf(stderr, "\n");
  std::cout << ablation_markdown(a) << "\nwrote " << (std::filesystem::path(a.out_dir) / "ablation.md").string()
            << ", ablation.json, models/ and eval/\n";
  return 0;
}

}  // namespace densereward::cli

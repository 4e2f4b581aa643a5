#include "core/workflows/export.h"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/common/errors.h"
#include "core/dataset/hdf5_reader.h"

extern char** environ;

namespace densereward {

SwiftExport export_swift_dataset(const std::string& dataset, const SwiftOptions& options, const std::string& out) {
  DatasetReader data(dataset, options.skip_damaged);
  return export_swift(data, options, out);
}

std::vector<DamagedEpisode> export_lerobot_dataset(const std::string& dataset, const LerobotOptions& o,
                                                   const std::string& out) {
  DatasetReader data(dataset, o.skip_damaged);  // the labels checked here, the frames by the tool as it reads them
  const std::vector<int> chosen = split_indices(data, o.split);
  if (chosen.empty()) throw ConfigError("the " + o.split.side + " side of '" + dataset + "' holds no usable episode");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(o.tool, ec))
    throw ConfigError("the LeRobot exporter '" + o.tool + "' is missing (--tool)");
  std::string episodes;
  for (int i : chosen) episodes += (episodes.empty() ? "" : ",") + std::to_string(i);
  std::vector<std::string> args = {o.python, o.tool, dataset, "--out", out, "--episodes", episodes,
                                   "--crf", std::to_string(o.crf)};
  if (o.overwrite) args.push_back("--overwrite");
  if (o.skip_damaged) args.push_back("--skip-damaged");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int err = ::posix_spawnp(&pid, o.python.c_str(), nullptr, nullptr, argv.data(), environ);
  if (err != 0) throw RunError("cannot run '" + o.python + "' (--python): " + std::strerror(err));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  constexpr int kMissingModules = 3, kDamaged = 4;  // tools/lerobot_export.py: MISSING_MODULES_EXIT, DAMAGED_EXIT
  if (WIFEXITED(status) && WEXITSTATUS(status) == kDamaged)
    throw RunError("the LeRobot export stopped at a damaged episode (named above) and wrote nothing; "
                   "--skip-damaged leaves damaged episodes out");
  if (WIFEXITED(status) && WEXITSTATUS(status) == kMissingModules)
    throw RunError("the LeRobot export needs pyarrow, PyAV and h5py in the Python that runs it (" + o.python +
                   "): install them there (pip install 'densereward[lerobot]', or pip install pyarrow av h5py), or name another Python with "
                   "--python or DENSEREWARD_PYTHON (a pip-installed densereward uses its own environment's)");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw RunError("the LeRobot export failed (" + o.python + " " + o.tool + " exited " +
                   (WIFEXITED(status) ? std::to_string(WEXITSTATUS(status)) : std::string("on a signal")) +
                   "; its message is above; it needs pyarrow, PyAV (av) and h5py, which `pip install lerobot` brings)");
  return data.damaged();
}

void export_model(Context& ctx, const std::string& model, const std::string& format, const std::string& trainer_name,
                  const std::string& out) {
  auto trainer = ctx.make_trainer(trainer_name);
  const Status s = trainer->export_model(model, format, out);
  if (!s) throw RunError(s.message());
  // The training record goes along, so `eval` can check the exported model's test sets too.
  std::error_code ec;
  if (std::filesystem::is_regular_file(model + ".json", ec))
    std::filesystem::copy_file(model + ".json", out + ".json", std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) throw RunError("cannot copy the training record to '" + out + ".json': " + ec.message());
}

}  // namespace densereward

// `densereward train` (fit a reward model to a dataset) and `densereward export onnx`.
#include <iostream>

#include "core/cli/commands.h"
#include "core/workflows/export.h"
#include "core/workflows/train.h"

namespace densereward::cli {

int train(Context& ctx, const TrainRequest& o) {
  const InterruptScope interrupt;
  const TrainOutcome t = densereward::train(ctx, o);
  const TrainingResult& r = t.result;
  if (r.stopped) {
    std::cerr << "interrupted after epoch " << r.epochs_done << "; continue with the same command and --resume\n";
    return 1;
  }
  const double best_mae = r.best_epoch > 0 ? r.epoch_val_mae[static_cast<size_t>(r.best_epoch - 1)] : -1.0;
  std::cout << "wrote " << o.out << " (epoch " << r.best_epoch << " of " << r.epochs_done << ": the lowest validation MAE, "
            << best_mae;
  if (r.best_epoch > 0 && static_cast<size_t>(r.best_epoch) <= r.epoch_val_rank.size())
    std::cout << ", candidate pairs in order " << r.epoch_val_rank[static_cast<size_t>(r.best_epoch - 1)];
  std::cout << "; final training loss " << r.epoch_loss.back() << "; " << static_cast<long>(r.samples_per_second)
            << " samples/s, peak memory " << static_cast<long>(t.peak_rss_mb) << " MB) and " << o.out << ".json\n";
  return 0;
}

int export_model(Context& ctx, const std::string& model, const std::string& format, const std::string& trainer,
                 const std::string& out) {
  densereward::export_model(ctx, model, format, trainer, out);
  std::cout << "wrote " << out << " (" << format << ")\n";
  return 0;
}

}  // namespace densereward::cli

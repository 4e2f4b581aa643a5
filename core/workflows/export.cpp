#include "core/workflows/export.h"

#include <filesystem>

#include "core/common/errors.h"
#include "core/dataset/hdf5_reader.h"

namespace densereward {

SwiftExport export_swift_dataset(const std::string& dataset, const SwiftOptions& options, const std::string& out) {
  DatasetReader data(dataset);
  return export_swift(data, options, out);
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

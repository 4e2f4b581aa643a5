// The export workflow: a dataset as ms-swift JSONL (core/dataset/swift_export.h), and a trained
// model in another format through the trainer plugin that wrote it (ONNX for the `onnx` scorer
// and other runtimes).
#pragma once

#include <string>

#include "core/dataset/swift_export.h"
#include "core/workflows/context.h"

namespace densereward {

// What was written to `out` (samples, episodes, the contract beside it).
SwiftExport export_swift_dataset(const std::string& dataset, const SwiftOptions& options, const std::string& out);

// Throws RunError with the trainer's reason when it cannot.
void export_model(Context& ctx, const std::string& model, const std::string& format, const std::string& trainer,
                  const std::string& out);

}  // namespace densereward

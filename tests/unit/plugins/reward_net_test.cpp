// The learned plugin's network and model files, linked directly: exact save/load, refusals of
// files whose parameters do not fit their metadata, and an ONNX export that passes ONNX's checker.
#include "reward_net.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace densereward::learned {
namespace {

namespace fs = std::filesystem;

std::string path(const std::string& name) { return ::testing::TempDir() + "reward_net_" + name; }

std::string load_error(const std::string& file) {
  try {
    load_model(file);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(RewardNet, SaveLoadRoundTripIsExact) {
  torch::manual_seed(5);
  InputSpec spec;
  spec.history = 1;
  spec.stride = 3;
  spec.size = 32;
  spec.text_dim = 16;
  RewardNet net(spec);
  net->eval();
  save_model(path("a.pt"), net);
  RewardNet back = load_model(path("a.pt"));
  EXPECT_EQ(back->spec.history, 1);
  EXPECT_EQ(back->spec.stride, 3);
  EXPECT_EQ(back->spec.size, 32);
  EXPECT_EQ(back->spec.text_dim, 16);
  torch::NoGradGuard no_grad;
  const torch::Tensor frames = torch::rand({5, spec.channels(), 32, 32}) - 0.5;
  const torch::Tensor text = torch::rand({5, 16});
  const torch::Tensor a = net->forward(frames, text), b = back->forward(frames, text);
  EXPECT_TRUE(torch::equal(a, b));
  EXPECT_GE(a.min().item<float>(), 0.0f);
  EXPECT_LE(a.max().item<float>(), 1.0f);
}

TEST(RewardNet, ParametersThatDoNotFitTheMetadataAreRefused) {
  InputSpec two;
  RewardNet net(two);
  // Metadata claiming three history frames over the parameters of a two-frame network.
  torch::serialize::OutputArchive archive;
  InputSpec three = two;
  three.history = 3;
  archive.write(kFormatKey, c10::IValue(std::string(kFormat)));
  for (const auto& [k, v] : reward_inputs::to_metadata(three)) archive.write(k, c10::IValue(v));
  net->save(archive);
  archive.save_to(path("mismatch.pt"));
  const std::string e = load_error(path("mismatch.pt"));
  EXPECT_NE(e.find("parameter 'c1.weight' has shape [16, 9, 5, 5]"), std::string::npos) << e;
  EXPECT_NE(e.find("needs [16, 12, 5, 5]"), std::string::npos) << e;
}

TEST(RewardNet, ArchivesOfOtherProgramsAreRefused) {
  torch::serialize::OutputArchive archive;
  archive.write("weight", torch::ones({3}));
  archive.save_to(path("foreign.pt"));
  std::string e = load_error(path("foreign.pt"));
  EXPECT_NE(e.find("not a DenseReward reward model"), std::string::npos) << e;
  // Metadata present but broken.
  torch::serialize::OutputArchive bad;
  bad.write(kFormatKey, c10::IValue(std::string(kFormat)));
  auto meta = reward_inputs::to_metadata(InputSpec{});
  meta["densereward.size"] = "sixty-four";
  for (const auto& [k, v] : meta) bad.write(k, c10::IValue(v));
  bad.save_to(path("badmeta.pt"));
  e = load_error(path("badmeta.pt"));
  EXPECT_NE(e.find("metadata 'densereward.size' is 'sixty-four'"), std::string::npos) << e;
}

TEST(RewardNet, InputSizeMustBeAMultipleOfSixteen) {
  InputSpec spec;
  spec.size = 40;
  EXPECT_THROW(RewardNet{spec}, std::runtime_error);
}

TEST(RewardNet, OnnxExportPassesTheChecker) {
  RewardNet net(InputSpec{});
  EXPECT_NO_THROW(export_onnx(net, path("net.onnx")));
  EXPECT_GT(fs::file_size(path("net.onnx")), 100000u);
  EXPECT_FALSE(fs::exists(path("net.onnx") + ".tmp"));
}

}  // namespace
}  // namespace densereward::learned

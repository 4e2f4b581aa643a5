// The learned plugin's network and model files, linked directly: exact save/load, refusals of
// files whose parameters do not fit their metadata, and an ONNX export that passes ONNX's checker.
#include "reward_net.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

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

InputSpec small_spec(std::vector<std::string> cameras) {
  InputSpec spec;
  spec.history = 1;
  spec.stride = 0.35;
  spec.size = 32;
  spec.text_dim = 16;
  spec.cameras = std::move(cameras);
  return spec;
}

TEST(RewardNet, SaveLoadRoundTripIsExactForBothArchitectures) {
  for (const auto& [arch, cameras] : {std::pair<std::string, std::vector<std::string>>{"v1", {}},
                                      {"v2", {"exterior", "wrist"}}}) {
    torch::manual_seed(5);
    const InputSpec spec = small_spec(cameras);
    RewardNet net(spec, arch);
    net->eval();
    save_model(path(arch + ".pt"), net);
    RewardNet back = load_model(path(arch + ".pt"));
    EXPECT_EQ(back->arch, arch);
    EXPECT_EQ(back->spec.history, 1);
    EXPECT_EQ(back->spec.stride, 0.35);
    EXPECT_EQ(back->spec.size, 32);
    EXPECT_EQ(back->spec.text_dim, 16);
    EXPECT_EQ(back->spec.cameras, cameras);
    torch::NoGradGuard no_grad;
    const torch::Tensor frames = torch::rand({5, spec.channels(), 32, 32}) - 0.5;
    const torch::Tensor text = torch::rand({5, 16});
    const torch::Tensor a = net->forward(frames, text), b = back->forward(frames, text);
    EXPECT_TRUE(torch::equal(a, b)) << arch;
    EXPECT_GE(a.min().item<float>(), 0.0f);
    EXPECT_LE(a.max().item<float>(), 1.0f);
  }
}

// Files of the first release: format 1, no architecture entry, the stride in 20 Hz frames.
TEST(RewardNet, FirstReleaseFilesReadAsV1WithTheirStrideInSeconds) {
  RewardNet net(InputSpec{}, "v1");
  torch::serialize::OutputArchive archive;
  archive.write(kFormatKey, c10::IValue(std::string(kFormatV1)));
  for (const auto& [k, v] : std::map<std::string, std::string>{{"densereward.history", "2"}, {"densereward.stride", "4"},
                                                               {"densereward.size", "64"}, {"densereward.text_dim", "64"}})
    archive.write(k, c10::IValue(v));
  net->save(archive);
  archive.save_to(path("release1.pt"));
  RewardNet back = load_model(path("release1.pt"));
  EXPECT_EQ(back->arch, "v1");
  EXPECT_NEAR(back->spec.stride, 0.2, 1e-12);
  EXPECT_TRUE(back->spec.cameras.empty());
}

TEST(RewardNet, ParametersThatDoNotFitTheMetadataAreRefused) {
  InputSpec two;
  RewardNet net(two, "v1");
  // Metadata claiming three history frames over the parameters of a two-frame network.
  torch::serialize::OutputArchive archive;
  InputSpec three = two;
  three.history = 3;
  archive.write(kFormatKey, c10::IValue(std::string(kFormat)));
  archive.write(kArchKey, c10::IValue(std::string("v1")));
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
  EXPECT_THROW(RewardNet(spec, "v2"), std::runtime_error);
  EXPECT_THROW(RewardNet(InputSpec{}, "v3"), std::runtime_error);
}

TEST(RewardNet, OnnxExportPassesTheChecker) {
  RewardNet v1(InputSpec{}, "v1");
  EXPECT_NO_THROW(export_onnx(v1, path("net.onnx")));
  EXPECT_GT(fs::file_size(path("net.onnx")), 100000u);
  EXPECT_FALSE(fs::exists(path("net.onnx") + ".tmp"));
  InputSpec two = small_spec({"exterior", "wrist"});
  RewardNet v2(two, "v2");
  EXPECT_NO_THROW(export_onnx(v2, path("net_v2.onnx")));
}

}  // namespace
}  // namespace densereward::learned

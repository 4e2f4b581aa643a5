#include "reward_net.h"

#include <onnx/checker.h>
#include <onnx/onnx_pb.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace densereward::learned {
namespace {

torch::nn::Conv2dOptions conv(int in, int out, int kernel) {
  return torch::nn::Conv2dOptions(in, out, kernel).stride(2).padding(kernel / 2);
}

int flat_features(const InputSpec& s) { return 128 * (s.size / 16) * (s.size / 16); }

constexpr int kTrunkChannels[4] = {32, 64, 128, 128};

std::vector<std::string> metadata_keys() {
  std::vector<std::string> keys{kFormatKey, kArchKey};
  for (const std::string& k : reward_inputs::metadata_keys()) keys.push_back(k);
  return keys;
}

}  // namespace

void check_spec(const InputSpec& s) {
  if (s.size < 16 || s.size % 16 != 0)
    throw std::runtime_error("the model's input size must be a multiple of 16 (four stride-2 layers), not " +
                             std::to_string(s.size));
}

RewardNetImpl::RewardNetImpl(const InputSpec& s, std::string a, double dropout) : spec(s), arch(std::move(a)) {
  check_spec(s);
  drop = register_module("drop", torch::nn::Dropout(dropout));
  text = register_module("text", torch::nn::Linear(s.text_dim, 32));
  if (arch == "v1") {
    if (s.views() != 1) throw std::runtime_error("architecture v1 sees one camera, not " + std::to_string(s.views()));
    c1 = register_module("c1", torch::nn::Conv2d(conv(s.channels(), 16, 5)));
    c2 = register_module("c2", torch::nn::Conv2d(conv(16, 32, 3)));
    c3 = register_module("c3", torch::nn::Conv2d(conv(32, 64, 3)));
    c4 = register_module("c4", torch::nn::Conv2d(conv(64, 128, 3)));
    fc1 = register_module("fc1", torch::nn::Linear(flat_features(s) + 32, 128));
    fc2 = register_module("fc2", torch::nn::Linear(128, 1));
  } else if (arch == "v2") {
    for (int v = 0; v < s.views(); ++v) {
      torch::nn::Sequential t;
      int in = s.channels_per_view();
      for (int out : kTrunkChannels) {
        t->push_back(torch::nn::Conv2d(conv(in, out, 3).bias(false)));
        t->push_back(torch::nn::BatchNorm2d(out));
        t->push_back(torch::nn::ReLU());
        in = out;
      }
      trunks.push_back(register_module("trunk" + std::to_string(v), t));
    }
    fc1 = register_module("fc1", torch::nn::Linear(flat_features(s) * s.views() + 32, 256));
    fc2 = register_module("fc2", torch::nn::Linear(256, 1));
    aux = register_module("aux", torch::nn::Linear(256, kAuxPhases + kAuxValues));
  } else {
    throw std::runtime_error("unknown model architecture '" + arch + "' (v1 or v2)");
  }
}

std::pair<torch::Tensor, torch::Tensor> RewardNetImpl::forward_all(const torch::Tensor& frames,
                                                                   const torch::Tensor& instruction) {
  const torch::Tensor t = torch::relu(text(instruction));
  if (arch == "v1") {
    torch::Tensor x = torch::relu(c1(frames));
    x = torch::relu(c2(x));
    x = torch::relu(c3(x));
    x = drop(torch::relu(c4(x)).flatten(1));
    return {torch::sigmoid(fc2(torch::relu(fc1(torch::cat({x, t}, 1))))), torch::Tensor()};
  }
  std::vector<torch::Tensor> parts;
  const auto views = frames.split(spec.channels_per_view(), 1);
  for (size_t v = 0; v < trunks.size(); ++v) parts.push_back(drop(trunks[v]->forward(views[v]).flatten(1)));
  parts.push_back(t);
  const torch::Tensor h = torch::relu(fc1(torch::cat(parts, 1)));
  return {torch::sigmoid(fc2(h)), aux(h)};
}

torch::Tensor RewardNetImpl::forward(const torch::Tensor& frames, const torch::Tensor& instruction) {
  return forward_all(frames, instruction).first;
}

void write_model(torch::serialize::OutputArchive& archive, RewardNet& net,
                 const std::map<std::string, std::string>& extra) {
  archive.write(kFormatKey, c10::IValue(std::string(kFormat)));
  archive.write(kArchKey, c10::IValue(net->arch));
  for (const auto& [k, v] : reward_inputs::to_metadata(net->spec)) archive.write(k, c10::IValue(v));
  for (const auto& [k, v] : extra) archive.write(k, c10::IValue(v));
  net->save(archive);
}

std::map<std::string, std::string> read_strings(torch::serialize::InputArchive& archive,
                                                const std::vector<std::string>& keys) {
  std::map<std::string, std::string> out;
  for (const std::string& k : keys) {
    c10::IValue v;
    if (archive.try_read(k, v) && v.isString()) out[k] = v.toStringRef();
  }
  return out;
}

RewardNet read_model(torch::serialize::InputArchive& archive, const std::string& where) {
  const auto meta = read_strings(archive, metadata_keys());
  auto format = meta.find(kFormatKey);
  if (format == meta.end())
    throw std::runtime_error(where + ": not a DenseReward reward model (no '" + std::string(kFormatKey) +
                             "' entry; an ONNX model goes to the 'onnx' scorer)");
  if (format->second != kFormat && format->second != kFormatV1)
    throw std::runtime_error(where + ": model format '" + format->second + "', this plugin reads '" + kFormat +
                             "' and '" + kFormatV1 + "'");
  const InputSpec spec = reward_inputs::from_metadata(meta, where);
  const auto arch = meta.find(kArchKey);
  RewardNet net(spec, arch == meta.end() ? std::string("v1") : arch->second);
  // libtorch's Module::load replaces each parameter with the stored tensor whatever its shape, so
  // the shapes are checked here against the architecture the metadata describes.
  std::map<std::string, std::vector<std::int64_t>> expected;
  for (const auto& p : net->named_parameters()) expected[p.key()] = p.value().sizes().vec();
  try {
    net->load(archive);
  } catch (const c10::Error& e) {
    throw std::runtime_error(where + ": the parameters do not load: " + e.what_without_backtrace());
  }
  for (const auto& p : net->named_parameters()) {
    const auto got = p.value().sizes().vec();
    if (got != expected[p.key()])
      throw std::runtime_error(where + ": parameter '" + p.key() + "' has shape " + c10::str(p.value().sizes()) +
                               ", the model's metadata (" + net->arch + ", " + spec.describe() + ", text_dim " +
                               std::to_string(spec.text_dim) + ") needs " +
                               c10::str(c10::IntArrayRef(expected[p.key()])));
  }
  net->eval();
  return net;
}

std::string describe_inputs(const std::string& arch, const InputSpec& spec) {
  return arch + ", " + spec.describe_inputs();
}

RewardNet load_model(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error(path + ": model file does not exist");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error& e) {
    throw std::runtime_error(path + ": cannot read the model file (truncated or not a libtorch archive): " +
                             e.what_without_backtrace());
  }
  return read_model(archive, path);
}

std::string model_bytes(RewardNet& net) {
  torch::serialize::OutputArchive archive;
  write_model(archive, net);
  std::ostringstream os;
  archive.save_to(os);
  return os.str();
}

void save_model(const std::string& path, RewardNet& net) { write_file(path, model_bytes(net)); }

void write_file(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out || !out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())) || !out.flush())
      throw std::runtime_error("cannot write '" + path + "'");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write '" + path + "': " + ec.message());
}

namespace {

void add_tensor(onnx::GraphProto& g, const std::string& name, const torch::Tensor& value) {
  const torch::Tensor t = value.detach().contiguous().to(torch::kFloat32);
  onnx::TensorProto* p = g.add_initializer();
  p->set_name(name);
  p->set_data_type(onnx::TensorProto::FLOAT);
  for (const std::int64_t d : t.sizes()) p->add_dims(d);
  p->set_raw_data(std::string(static_cast<const char*>(t.data_ptr()), t.numel() * sizeof(float)));
}

onnx::NodeProto& add_node(onnx::GraphProto& g, const std::string& op, std::vector<std::string> in,
                          const std::string& out) {
  onnx::NodeProto* n = g.add_node();
  n->set_op_type(op);
  n->set_name(out);
  for (auto& i : in) n->add_input(i);
  n->add_output(out);
  return *n;
}

void ints_attribute(onnx::NodeProto& n, const std::string& name, const std::vector<std::int64_t>& v) {
  onnx::AttributeProto* a = n.add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::INTS);
  for (auto x : v) a->add_ints(x);
}

void int_attribute(onnx::NodeProto& n, const std::string& name, std::int64_t v) {
  onnx::AttributeProto* a = n.add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::INT);
  a->set_i(v);
}

void value_info(onnx::ValueInfoProto* vi, const std::string& name, const std::vector<std::int64_t>& dims) {
  vi->set_name(name);
  auto* tt = vi->mutable_type()->mutable_tensor_type();
  tt->set_elem_type(onnx::TensorProto::FLOAT);
  auto* shape = tt->mutable_shape();
  shape->add_dim()->set_dim_param("batch");
  for (auto d : dims) shape->add_dim()->set_dim_value(d);
}

}  // namespace

namespace {

// v2's convolution and batch normalisation as one convolution with bias (inference: the running
// statistics), so that the graph needs no normalisation node.
std::pair<torch::Tensor, torch::Tensor> folded(torch::nn::Conv2dImpl& c, torch::nn::BatchNorm2dImpl& bn) {
  const torch::Tensor scale = bn.weight / torch::sqrt(bn.running_var + bn.options.eps());
  const torch::Tensor w = c.weight * scale.view({-1, 1, 1, 1});
  const torch::Tensor b = bn.bias - bn.running_mean * scale;
  return {w, b};
}

}  // namespace

void export_onnx(RewardNet& net, const std::string& out_path) {
  torch::NoGradGuard no_grad;
  const InputSpec& s = net->spec;
  onnx::ModelProto m;
  m.set_ir_version(7);
  m.set_producer_name("densereward");
  m.set_model_version(1);
  auto* opset = m.add_opset_import();
  opset->set_domain("");
  opset->set_version(11);
  auto meta = reward_inputs::to_metadata(s);
  meta[kArchKey] = net->arch;
  for (const auto& [k, v] : meta) {
    auto* p = m.add_metadata_props();
    p->set_key(k);
    p->set_value(v);
  }
  onnx::GraphProto& g = *m.mutable_graph();
  g.set_name("densereward_reward_net");
  value_info(g.add_input(), "frames", {s.channels(), s.size, s.size});
  value_info(g.add_input(), "instruction", {s.text_dim});
  value_info(g.add_output(), "reward", {1});
  auto conv_node = [&](const std::string& in, const std::string& n, std::int64_t k) {
    onnx::NodeProto& node = add_node(g, "Conv", {in, n + ".weight", n + ".bias"}, n);
    ints_attribute(node, "kernel_shape", {k, k});
    ints_attribute(node, "strides", {2, 2});
    ints_attribute(node, "pads", {k / 2, k / 2, k / 2, k / 2});
    add_node(g, "Relu", {n}, n + ".relu");
    return n + ".relu";
  };
  std::vector<std::string> joined;
  if (net->arch == "v1") {
    std::string x = "frames";
    const std::pair<const char*, torch::nn::Conv2d*> convs[] = {{"c1", &net->c1}, {"c2", &net->c2}, {"c3", &net->c3}, {"c4", &net->c4}};
    for (const auto& [name, c] : convs) {
      add_tensor(g, std::string(name) + ".weight", (*c)->weight);
      add_tensor(g, std::string(name) + ".bias", (*c)->bias);
      x = conv_node(x, name, (*c)->options.kernel_size()->at(0));
    }
    int_attribute(add_node(g, "Flatten", {x}, "flat"), "axis", 1);
    joined.push_back("flat");
  } else {
    std::vector<std::string> views{"frames"};
    if (s.views() > 1) {
      views.clear();
      onnx::NodeProto* split = g.add_node();
      split->set_op_type("Split");
      split->set_name("views");
      split->add_input("frames");
      for (int v = 0; v < s.views(); ++v) {
        views.push_back("view" + std::to_string(v));
        split->add_output(views.back());
      }
      int_attribute(*split, "axis", 1);
      ints_attribute(*split, "split", std::vector<std::int64_t>(static_cast<size_t>(s.views()), s.channels_per_view()));
    }
    for (size_t v = 0; v < net->trunks.size(); ++v) {
      std::string x = views[v];
      for (size_t layer = 0; layer < 4; ++layer) {
        auto& c = *net->trunks[v]->ptr(layer * 3)->as<torch::nn::Conv2d>();
        auto& bn = *net->trunks[v]->ptr(layer * 3 + 1)->as<torch::nn::BatchNorm2d>();
        const auto [w, b] = folded(c, bn);
        const std::string n = "trunk" + std::to_string(v) + "." + std::to_string(layer);
        add_tensor(g, n + ".weight", w);
        add_tensor(g, n + ".bias", b);
        x = conv_node(x, n, 3);
      }
      const std::string flat = "flat" + std::to_string(v);
      int_attribute(add_node(g, "Flatten", {x}, flat), "axis", 1);
      joined.push_back(flat);
    }
  }
  for (const char* layer : {"text", "fc1", "fc2"}) {
    torch::nn::Linear& l = std::string(layer) == "text" ? net->text : std::string(layer) == "fc1" ? net->fc1 : net->fc2;
    add_tensor(g, std::string(layer) + ".weight", l->weight);
    add_tensor(g, std::string(layer) + ".bias", l->bias);
  }
  auto gemm = [&](const std::string& in, const std::string& layer) {
    int_attribute(add_node(g, "Gemm", {in, layer + ".weight", layer + ".bias"}, layer), "transB", 1);
  };
  gemm("instruction", "text");
  add_node(g, "Relu", {"text"}, "text.relu");
  joined.push_back("text.relu");
  int_attribute(add_node(g, "Concat", joined, "joined"), "axis", 1);
  gemm("joined", "fc1");
  add_node(g, "Relu", {"fc1"}, "fc1.relu");
  gemm("fc1.relu", "fc2");
  add_node(g, "Sigmoid", {"fc2"}, "reward");
  try {
    onnx::checker::check_model(m);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("the exported ONNX graph does not pass ONNX's checker: ") + e.what());
  }
  write_file(out_path, m.SerializeAsString());
}

torch::Tensor pairwise_rank_loss(const torch::Tensor& scores, const torch::Tensor& labels, double min_gap,
                                 double temperature) {
  // d[g][i][j] = s_i - s_j; gap[g][i][j] = y_i - y_j, kept where it exceeds min_gap.
  const torch::Tensor d = scores.unsqueeze(2) - scores.unsqueeze(1);
  const torch::Tensor gap = labels.unsqueeze(2) - labels.unsqueeze(1);
  const torch::Tensor weight = gap * gap.gt(min_gap).to(gap.dtype());
  const torch::Tensor total = weight.sum();
  const torch::Tensor per_pair = temperature * torch::nn::functional::softplus(-d / temperature);
  return (weight * per_pair).sum() / total.clamp_min(1e-12);
}

std::vector<float> rank_keys(std::span<const float> labels, std::span<const float> distances, double slope) {
  std::vector<float> keys(labels.begin(), labels.end());
  if (!(slope > 0) || distances.size() != labels.size()) return keys;
  float closest = std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i] <= 0.0f) closest = std::min(closest, distances[i]);
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i] <= 0.0f) keys[i] = static_cast<float>(-slope * static_cast<double>(distances[i] - closest));
  return keys;
}

OrderAgreement order_agreement(const torch::Tensor& scores, const torch::Tensor& labels, double min_gap) {
  const torch::Tensor d = (scores.unsqueeze(2) - scores.unsqueeze(1)).detach();
  const torch::Tensor pairs = (labels.unsqueeze(2) - labels.unsqueeze(1)).gt(min_gap);
  OrderAgreement out;
  out.pairs = pairs.sum().item<long>();
  out.agree = (d.gt(0).logical_and(pairs)).sum().item<double>() + 0.5 * (d.eq(0).logical_and(pairs)).sum().item<double>();
  return out;
}

}  // namespace densereward::learned

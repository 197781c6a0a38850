// DiG-Net training cost: milliseconds per training step of the shipped model's configuration,
// split by phase (half-precision batch to float, augmentation, forward, loss, backward, optimizer
// step), on the threads the training configuration asks for. With --trace FILE, one more set of
// steps is recorded by libtorch's profiler as a Chrome trace (per-operator times).
// Run: build/bench/bench_training [--model FILE] [--config FILE] [--batch N] [--steps N] [--threads
// N]
//                                 [--trace FILE]

#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/perception/training.hpp"
#include "model/augment.hpp"
#include "model/model_impl.hpp"
#include "model/rstdal.hpp"

namespace {

using namespace digfleet::perception;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string model = DIGFLEET_SHIPPED_MODEL;
  std::string config = DIGFLEET_SOURCE_DIR "/models/dignet-train.json";  // the augmentations
  int batch = 16;
  int steps = 20;
  int threads = 2;
  std::string trace;
};

struct PhaseTimes {
  double cast = 0, augment = 0, forward = 0, loss = 0, backward = 0, step = 0;
  double total() const { return cast + augment + forward + loss + backward + step; }
};

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// One training step as training.cpp runs it (AdamW, cosine cross-entropy at the model's scale:
// RSTDAL adds a few elementwise operations on a (B, 13) tensor), timed by phase.
void train_step(model::Classifier& net, torch::optim::Optimizer& optimizer,
                const AugmentConfig& augment, const torch::Tensor& stored,
                const torch::Tensor& stored_labels, double cosine_scale, PhaseTimes& t) {
  const auto t0 = Clock::now();
  auto clips = stored.to(torch::kFloat);
  auto labels = stored_labels.clone();
  const auto t1 = Clock::now();
  clips = model::augment_batch(clips, labels, augment);
  const auto t2 = Clock::now();
  const auto cosine = net->forward(clips).cosine;
  const auto t3 = Clock::now();
  const auto loss = model::cosine_cross_entropy(cosine, labels, cosine_scale);
  const auto t4 = Clock::now();
  optimizer.zero_grad();
  loss.backward();
  const auto t5 = Clock::now();
  optimizer.step();
  const auto t6 = Clock::now();
  t.cast += ms_between(t0, t1);
  t.augment += ms_between(t1, t2);
  t.forward += ms_between(t2, t3);
  t.loss += ms_between(t3, t4);
  t.backward += ms_between(t4, t5);
  t.step += ms_between(t5, t6);
}

int usage(const char* message) {
  std::fprintf(stderr,
               "bench_training: %s\nusage: bench_training [--model FILE] [--config FILE] [--batch "
               "N] [--steps N] "
               "[--threads N] [--trace FILE]\n",
               message);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) return usage(("missing value after " + flag).c_str());
    const std::string value = argv[++i];
    if (flag == "--model") {
      o.model = value;
    } else if (flag == "--config") {
      o.config = value;
    } else if (flag == "--batch") {
      o.batch = std::atoi(value.c_str());
    } else if (flag == "--steps") {
      o.steps = std::atoi(value.c_str());
    } else if (flag == "--threads") {
      o.threads = std::atoi(value.c_str());
    } else if (flag == "--trace") {
      o.trace = value;
    } else {
      return usage(("unknown flag " + flag).c_str());
    }
  }
  if (o.batch < 1 || o.steps < 1 || o.threads < 1) return usage("counts must be positive");

  auto loaded = GestureModel::load(o.model);
  if (!loaded) {
    std::fprintf(stderr, "bench_training: %s\n", loaded.error().message.c_str());
    return 1;
  }
  torch::set_num_threads(o.threads);
  torch::manual_seed(1);
  const ModelConfig& config = loaded->config();
  model::Classifier& net = loaded->impl().net;
  net->train();
  torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(5e-4));
  auto train_config = load_train_config(o.config);
  if (!train_config) {
    std::fprintf(stderr, "bench_training: %s\n", train_config.error().message.c_str());
    return 1;
  }
  const AugmentConfig& augment = train_config->augment;
  const auto stored =
      torch::randn({o.batch, config.frames, 6, config.size, config.size}).to(torch::kHalf);
  const auto labels = torch::randint(0, kClassCount, {o.batch}, torch::kLong);

  PhaseTimes warm;
  for (int i = 0; i < 3; ++i)
    train_step(net, optimizer, augment, stored, labels, config.cosine_scale, warm);
  PhaseTimes t;
  for (int i = 0; i < o.steps; ++i)
    train_step(net, optimizer, augment, stored, labels, config.cosine_scale, t);
  const double n = o.steps;
  std::printf("model %s, batch %d, %d threads, %d steps\n", o.model.c_str(), o.batch, o.threads,
              o.steps);
  std::printf(
      "ms a step: cast %.1f  augment %.1f  forward %.1f  loss %.2f  backward %.1f  "
      "optimizer %.1f  total %.1f  (%.2f ms a clip)\n",
      t.cast / n, t.augment / n, t.forward / n, t.loss / n, t.backward / n, t.step / n,
      t.total() / n, t.total() / n / o.batch);
  if (!o.trace.empty()) {
    PhaseTimes traced;
    torch::autograd::profiler::RecordProfile profile(o.trace);
    for (int i = 0; i < 5; ++i)
      train_step(net, optimizer, augment, stored, labels, config.cosine_scale, traced);
  }
  return 0;
}

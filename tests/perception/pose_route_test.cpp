// The pose route (ModelConfig::architecture "pose-route"): its pose network, its schedule, its
// configuration and its two-stage training (internals through the private headers of
// digfleet_perception). The classifier contract (classifier_contract_test.cpp) covers it too.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "digfleet/core/pose_tracks.hpp"
#include "digfleet/perception/dataset_cache.hpp"
#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/perception/training.hpp"
#include "model/model_impl.hpp"
#include "model/pose_network.hpp"
#include "model/pose_route_training.hpp"
#include "test_support.hpp"
#include "tiny_cached_dataset.hpp"
#include "tiny_model.hpp"

namespace digfleet::perception {
namespace {

namespace fs = std::filesystem;
using testing_support::TempDir;
using testing_support::write_tiny_cached_dataset;

ModelConfig tiny_route_config() {
  return testing_support::tiny_model_config("pose-route");
}

model::PoseRouteImpl& route_of(GestureModel& model) {
  return dynamic_cast<model::PoseRouteImpl&>(*model.impl().net);
}

TEST(PoseNetwork, ReadsOneKeypointPerJointInEveryFrameInsideTheCrop) {
  torch::manual_seed(1);
  model::PoseNetwork net(ClipTensor::kChannels, 8, kPoseKeypointCount);
  net->eval();
  const auto keypoints = net->forward(torch::randn({2, 3, ClipTensor::kChannels, 32, 32}));
  ASSERT_EQ(keypoints.sizes(), (std::vector<int64_t>{2, 3, kPoseKeypointCount, 2}));
  // A soft arg-max over 16 x 16 cells: within the outermost cells' centres.
  EXPECT_LE(keypoints.abs().max().item<double>(), 15.0 / 16.0 + 1e-6);
  // The frames are read one by one: a frame's keypoints do not depend on the others.
  const auto clips = torch::randn({1, 2, ClipTensor::kChannels, 32, 32});
  const auto both = net->forward(clips);
  const auto alone = net->forward(clips.narrow(1, 1, 1));
  EXPECT_TRUE(torch::allclose(both.narrow(1, 1, 1), alone, 1e-5, 1e-6));
}

TEST(PoseNetwork, UnknownKeypointsGoToTheCropsCentreForTheTemporalNetwork) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto known = model::known_keypoints(torch::tensor({0.5f, nan, -0.25f}));
  EXPECT_EQ(known[0].item<float>(), 0.5f);
  EXPECT_EQ(known[1].item<float>(), 0.0f);
  EXPECT_EQ(known[2].item<float>(), -0.25f);
}

TEST(PoseRoute, ClassifiesTheTrajectoriesOfTheKeypointsItReads) {
  auto model = GestureModel::create(tiny_route_config(), 2);
  ASSERT_TRUE(model.ok()) << model.error().message;
  torch::NoGradGuard no_grad;
  const auto clips = torch::randn({2, 4, ClipTensor::kChannels, 32, 32});
  const auto out = model->impl().net->forward(clips);
  ASSERT_EQ(out.keypoints.sizes(), (std::vector<int64_t>{2, 4, kPoseKeypointCount, 2}));
  ASSERT_EQ(out.cosine.sizes(), (std::vector<int64_t>{2, kClassCount}));
  auto& route = route_of(*model);
  const auto keypoints = route.pose_network()->forward(clips);
  EXPECT_TRUE(torch::equal(out.keypoints, keypoints));
  EXPECT_TRUE(torch::equal(out.cosine, route.temporal()->forward(keypoints).cosine));
}

TEST(PoseRoute, ItsWidthAndItsTrainingAreWrittenForItAloneAndReadBack) {
  ModelConfig config = tiny_route_config();
  config.pose_network_width = 12;
  const auto read = model_config_from_json(model_config_to_json(config), "m.json");
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(read->pose_network_width, 12);
  EXPECT_EQ(model_config_to_json(testing_support::tiny_model_config()).find("pose_network_width"),
            std::string::npos);
  config.pose_network_width = 7;
  const auto odd = model_config_from_json(model_config_to_json(config), "m.json");
  ASSERT_FALSE(odd.ok());
  EXPECT_EQ(odd.error().message,
            "m.json: model.pose_network_width must be an even number in 4..256, is 7");

  TrainConfig train;
  EXPECT_EQ(train_config_to_json(train).find("pose_route"), std::string::npos);
  train.model = tiny_route_config();
  train.pose_route.pose_epochs = 3;
  train.pose_route.keypoint_jitter = 0.02;
  const auto parsed = parse_train_config(train_config_to_json(train), "t.json");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_EQ(parsed->pose_route.pose_epochs, 3);
  EXPECT_EQ(parsed->pose_route.keypoint_jitter, 0.02);
  EXPECT_EQ(train_config_to_json(*parsed), train_config_to_json(train));
  const auto unknown = parse_train_config(R"({"pose_route": {"pose_epoch": 3}})", "t.json");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("pose_epoch"), std::string::npos)
      << unknown.error().message;
  const auto zero = parse_train_config(
      R"({"model": {"architecture": "pose-route"}, "pose_route": {"temporal_epochs": 0}})",
      "t.json");
  ASSERT_FALSE(zero.ok());
  EXPECT_EQ(zero.error().message,
            "t.json: pose_route's epochs, frames_per_clip, batches and learning rates must be "
            "positive");
  const auto elsewhere = parse_train_config(R"({"pose_route": {"temporal_epochs": 9}})", "t.json");
  ASSERT_FALSE(elsewhere.ok());
  EXPECT_EQ(elsewhere.error().message,
            "t.json: pose_route needs model.architecture \"pose-route\", is \"dignet\"");
}

TEST(PoseRoute, MirroringFlipsOnlyTheFlippedClipsAndSwapsTheirSides) {
  torch::manual_seed(5);
  const auto keypoints = torch::rand({2, 3, kPoseKeypointCount, 2}) * 2 - 1;
  const auto flipped = torch::tensor({false, true});
  const auto out = model::mirrored_where(keypoints, flipped);
  EXPECT_TRUE(torch::allclose(out[0], keypoints[0], 0.0, 1e-6));
  for (int k = 0; k < kPoseKeypointCount; ++k) {
    const int mirror = mirrored_keypoint(k);
    EXPECT_TRUE(torch::allclose(out[1].select(1, k).select(1, 0),
                                -keypoints[1].select(1, mirror).select(1, 0), 0.0, 1e-6))
        << "keypoint " << k;
    EXPECT_TRUE(torch::allclose(out[1].select(1, k).select(1, 1),
                                keypoints[1].select(1, mirror).select(1, 1), 0.0, 1e-6))
        << "keypoint " << k;
  }
}

// The tiny pose route in a few epochs on the 13 tiny clips, validated on the same.
TrainConfig tiny_route_training() {
  TrainConfig config;
  config.model = tiny_route_config();
  config.pose_route.pose_epochs = 4;
  config.pose_route.frames_per_clip = 2;
  config.pose_route.pose_batch_clips = 4;
  config.pose_route.temporal_epochs = 12;
  config.pose_route.temporal_batch = 13;
  config.augment.enabled = false;
  return config;
}

TrainRun tiny_route_run(const TempDir& dir, const fs::path& data, const std::string& name) {
  TrainRun run;
  run.train_caches = {data / "cache"};
  run.val_caches = {data / "cache"};
  run.out = dir.path() / name;
  return run;
}

// The accuracy of `model` on every clip of a cache.
double accuracy_on(const GestureModel& model, const fs::path& cache) {
  const auto index = read_cache_index(cache);
  if (!index) return -1;
  int right = 0;
  for (const CacheIndexEntry& entry : *index) {
    const auto clip = read_cached_clip(entry.file);
    if (!clip) return -1;
    const auto prediction = model.predict(clip->tensor);
    if (!prediction) return -1;
    right += prediction->label == entry.label_id ? 1 : 0;
  }
  return double(right) / double(index->size());
}

TEST(Training, ThePoseRouteTrainsBothStagesAndWritesTheMostAccurateTemporalEpoch) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 31, /*poses=*/true);
  ASSERT_FALSE(data.empty());
  const TrainConfig config = tiny_route_training();
  const TrainRun run = tiny_route_run(dir, data, "route.pt");
  const auto report = train_model(config, run);
  ASSERT_TRUE(report.ok()) << report.error().message;

  // Stage 1 learns the keypoints and is written beside the model.
  ASSERT_EQ(report->pose_epochs.size(), 4U);
  EXPECT_LT(report->pose_epochs.back().train_error, report->pose_epochs.front().train_error);
  EXPECT_GT(report->pose_epochs.back().val_error, 0.0);
  EXPECT_TRUE(fs::is_regular_file(dir.path() / "route.pt.pose-network.pt"));
  // Stage 2: every epoch reported, the most accurate one kept and written.
  ASSERT_EQ(report->epochs.size(), 12U);
  EXPECT_LT(report->epochs.back().train_loss, report->epochs.front().train_loss);
  double best = -1;
  for (const EpochReport& e : report->epochs) best = std::max(best, e.val_accuracy);
  EXPECT_EQ(report->best_val_accuracy, best);
  EXPECT_EQ(report->epochs[report->best_epoch - 1].val_accuracy, best);
  EXPECT_EQ(report->train_clips, 13);
  const auto model = GestureModel::load(run.out);
  ASSERT_TRUE(model.ok()) << model.error().message;
  EXPECT_EQ(model->config().architecture, "pose-route");
  EXPECT_DOUBLE_EQ(accuracy_on(*model, data / "cache"), best);
}

TEST(Training, ThePoseRouteReadsItsFirstStageFromAFileOrFromItsOwnOnResume) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 32, /*poses=*/true);
  ASSERT_FALSE(data.empty());
  const TrainConfig config = tiny_route_training();
  TrainRun first = tiny_route_run(dir, data, "first.pt");
  const auto first_report = train_model(config, first);
  ASSERT_TRUE(first_report.ok()) << first_report.error().message;
  auto trained = GestureModel::load(first.out);
  ASSERT_TRUE(trained.ok()) << trained.error().message;

  TrainRun reuse = tiny_route_run(dir, data, "second.pt");
  reuse.pose_network = dir.path() / "first.pt.pose-network.pt";
  const auto report = train_model(config, reuse);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_TRUE(report->pose_epochs.empty());
  // Stage 2 is the same whether stage 1 was trained in the run or read: the same epochs, the
  // same model.
  ASSERT_EQ(report->epochs.size(), first_report->epochs.size());
  for (std::size_t e = 0; e < report->epochs.size(); ++e) {
    EXPECT_EQ(report->epochs[e].train_loss, first_report->epochs[e].train_loss) << e;
    EXPECT_EQ(report->epochs[e].val_accuracy, first_report->epochs[e].val_accuracy) << e;
  }
  auto second = GestureModel::load(reuse.out);
  ASSERT_TRUE(second.ok()) << second.error().message;
  {
    torch::NoGradGuard no_grad;
    const auto clips = torch::randn({1, 4, ClipTensor::kChannels, 32, 32});
    EXPECT_TRUE(torch::equal(second->impl().net->forward(clips).cosine,
                             trained->impl().net->forward(clips).cosine));
  }

  TrainRun resumed = tiny_route_run(dir, data, "first.pt");
  resumed.resume = true;
  const auto again = train_model(config, resumed);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_TRUE(again->pose_epochs.empty());
}

// The temporal network keeps its most accurate validation epoch, not its last: on validation
// labels drawn at random the best epoch comes early, and the network scores it afterwards.
TEST(PoseRoute, TheTemporalNetworkKeepsItsMostAccurateEpochsWeights) {
  torch::manual_seed(7);
  const auto train = torch::rand({26, 6, kPoseKeypointCount, 2}) * 2 - 1;
  const auto train_labels = torch::arange(26, torch::kLong) % kClassCount;
  const auto val = torch::rand({40, 6, kPoseKeypointCount, 2}) * 2 - 1;
  const auto val_labels = torch::randint(kClassCount, {40}, torch::kLong);
  PoseRouteTraining options;
  options.temporal_epochs = 10;
  options.temporal_batch = 13;
  model::PoseStream net(kPoseKeypointCount, 16, kClassCount, 0.0);
  const auto result = model::train_temporal_network(net, train, train_labels, val, val_labels,
                                                    options, 16.0, 3, {});
  ASSERT_EQ(result.epochs.size(), 10U);
  ASSERT_LT(result.best_epoch, 10) << "the check below needs an earlier best epoch";
  const auto accuracy = model::class_probabilities(net, val, 16.0)
                            .argmax(1)
                            .eq(val_labels)
                            .to(torch::kDouble)
                            .mean()
                            .item<double>();
  EXPECT_EQ(accuracy, result.best_val_accuracy);
  EXPECT_EQ(result.epochs[result.best_epoch - 1].val_accuracy, result.best_val_accuracy);
  EXPECT_GT(result.best_val_accuracy, result.epochs.back().val_accuracy);
}

TEST(Training, ThePoseRouteRefusesAWrongPoseNetworkCachesWithoutPosesAndInit) {
  TempDir dir;
  const auto data = write_tiny_cached_dataset(dir, 33, /*poses=*/true);
  ASSERT_FALSE(data.empty());
  TrainConfig config = tiny_route_training();
  config.pose_route.pose_epochs = 1;
  config.pose_route.temporal_epochs = 1;
  ASSERT_TRUE(train_model(config, tiny_route_run(dir, data, "narrow.pt")).ok());

  TrainConfig wider = config;
  wider.model.pose_network_width = 16;
  TrainRun run = tiny_route_run(dir, data, "wide.pt");
  run.pose_network = dir.path() / "narrow.pt.pose-network.pt";
  const auto wrong = train_model(wider, run);
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().message,
            "--pose-network " + run.pose_network.string() +
                ": its down2.0.weight is [4, 6, 3, 3], the configuration's pose network has [8, "
                "6, 3, 3] (another model.pose_network_width?)");

  TrainRun init = tiny_route_run(dir, data, "init.pt");
  init.init = dir.path() / "narrow.pt";
  const auto refused = train_model(config, init);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().message,
            "--init " + init.init.string() +
                ": the pose route does not fine-tune; its stage 1 can be read from a file "
                "(TrainRun::pose_network)");

  TempDir plain_dir;
  const auto plain = write_tiny_cached_dataset(plain_dir, 34);
  ASSERT_FALSE(plain.empty());
  const auto posed = train_model(config, tiny_route_run(plain_dir, plain, "route.pt"));
  ASSERT_FALSE(posed.ok());
  EXPECT_EQ(posed.error().message,
            "--data: " + (plain / "cache" / "000000.dgc").string() +
                ": no keypoints in the cached clip (pose_loss_weight and the pose route need "
                "caches made with digfleet preprocess --poses)");
}

}  // namespace
}  // namespace digfleet::perception

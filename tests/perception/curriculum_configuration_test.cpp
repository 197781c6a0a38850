// The curriculum's training configurations in models/ (make dignet) against the models they
// trained: the shipped model's card, and each stage's card inside it (under init), names the
// configuration file its stage was trained with, and each file still says what that card
// recorded; the Makefile runs the stages with those files in that order; and every stage's
// network and frame selection is the shipped model's, so that every --init fits and the front
// end selects frames as every stage's caches did.

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "digfleet/perception/gesture_model.hpp"
#include "digfleet/perception/training.hpp"

namespace digfleet::perception {
namespace {

const std::string kSource = std::string(DIGFLEET_SOURCE_DIR) + "/";
// The curriculum's configurations, from its last stage to its first, as the cards nest them.
const std::vector<std::string> kStages = {
    "models/dignet-views-train.json", "models/dignet-detector-train.json",
    "models/dignet-train.json", "models/dignet-near-train.json"};

std::string read_text(const std::string& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The value of `--config` in a card's command.
std::string config_argument(const std::string& command) {
  const std::string flag = "--config ";
  const auto at = command.find(flag);
  if (at == std::string::npos) return {};
  const auto start = at + flag.size();
  return command.substr(start, command.find(' ', start) - start);
}

TEST(CurriculumConfiguration, EveryStagesCardNamesTheFileItWasTrainedWith) {
  const auto card = nlohmann::json::parse(read_text(kSource + "models/dignet.json"));
  std::vector<std::string> files;
  for (const nlohmann::json* stage = &card; stage != nullptr;) {
    const std::string file = config_argument(stage->at("command").get<std::string>());
    ASSERT_FALSE(file.empty()) << stage->at("command");
    files.push_back(file);
    const auto recorded = parse_train_config(stage->at("config").dump(), file + " (card)");
    const auto current = load_train_config(kSource + file);
    ASSERT_TRUE(recorded.ok()) << recorded.error().message;
    ASSERT_TRUE(current.ok()) << current.error().message;
    EXPECT_EQ(train_config_to_json(*current), train_config_to_json(*recorded)) << file;
    const auto init = stage->find("init");
    stage = init != stage->end() && init->contains("card") ? &init->at("card") : nullptr;
  }
  EXPECT_EQ(files, kStages);

  // make dignet runs them from the first stage to the last.
  const std::string makefile = read_text(kSource + "Makefile");
  std::size_t previous = 0;
  for (auto stage = kStages.rbegin(); stage != kStages.rend(); ++stage) {
    const std::string name = "$(DIGNET_CONFIGS)/" + stage->substr(stage->find('/') + 1);
    const auto at = makefile.find(name, previous);
    ASSERT_NE(at, std::string::npos) << name << " after byte " << previous << " of the Makefile";
    previous = at + name.size();
  }
}

TEST(CurriculumConfiguration, EveryStageDescribesTheShippedModel) {
  const auto shipped = GestureModel::load(kSource + "models/dignet.pt");
  const auto near = GestureModel::load(kSource + "models/dignet-near.pt");
  ASSERT_TRUE(shipped.ok()) << shipped.error().message;
  ASSERT_TRUE(near.ok()) << near.error().message;
  EXPECT_EQ(model_config_to_json(near->config()), model_config_to_json(shipped->config()));
  for (const std::string& stage : kStages) {
    const auto config = load_train_config(kSource + stage);
    ASSERT_TRUE(config.ok()) << config.error().message;
    EXPECT_EQ(model_config_to_json(config->model), model_config_to_json(shipped->config()))
        << stage;
    EXPECT_EQ(config->keep, "val-accuracy") << stage;
  }
}

// The camera-motion stage (`make dignet-camera-motion`) is stage 4's recipe on crops with the
// camera's motion taken out, and nothing else; the Makefile runs it with that file.
TEST(CurriculumConfiguration, TheCameraMotionStageIsStageFourOnCompensatedCrops) {
  const auto stage4 = load_train_config(kSource + "models/dignet-views-train.json");
  const auto tune = load_train_config(kSource + "models/dignet-camera-motion-train.json");
  ASSERT_TRUE(stage4.ok()) << stage4.error().message;
  ASSERT_TRUE(tune.ok()) << tune.error().message;
  TrainConfig expected = *stage4;
  expected.model.compensate_camera_motion = true;
  EXPECT_EQ(train_config_to_json(*tune), train_config_to_json(expected));
  EXPECT_NE(read_text(kSource + "Makefile").find("--config models/dignet-camera-motion-train.json"),
            std::string::npos);
}

}  // namespace
}  // namespace digfleet::perception

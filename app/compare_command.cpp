// digfleet compare: two recognizers' predictions on the same clips (eval --predictions), paired:
// the difference of their accuracies with its standard error, clips independent and clustered by
// performer, the exact McNemar test, and each performer's accuracy with both.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.hpp"
#include "digfleet/perception/paired_comparison.hpp"
#include "json_lines.hpp"

namespace digfleet::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CompareArguments {
  std::string a;     // predictions of the reference (eval --predictions)
  std::string b;     // predictions of the candidate
  std::string data;  // the dataset both were evaluated on (its manifest names the performers)
  std::string json_out;
};

struct ClipOutcome {
  int truth = 0;
  int predicted = 0;
};

std::optional<std::map<std::string, ClipOutcome>> read_predictions(const std::string& path) {
  std::map<std::string, ClipOutcome> out;
  const Status read = read_json_lines(path, [&](const json& e) {
    const std::string video = e.at("video").get<std::string>();
    if (!out.emplace(video, ClipOutcome{e.at("truth").get<int>(), e.at("predicted").get<int>()})
             .second)
      throw std::runtime_error("video " + video + " appears twice");
    return true;
  });
  if (!read) {
    std::cerr << "digfleet compare: " << read.error().message << '\n';
    return std::nullopt;
  }
  if (out.empty()) {
    std::cerr << "digfleet compare: " << path << ": no predictions\n";
    return std::nullopt;
  }
  return out;
}

std::string percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", 100.0 * fraction);
  return text;
}

int run_compare(const CompareArguments& a) {
  const auto predictions_a = read_predictions(a.a);
  if (!predictions_a) return 1;
  const auto predictions_b = read_predictions(a.b);
  if (!predictions_b) return 1;
  const fs::path manifest = fs::path(a.data) / "manifest.jsonl";
  std::map<std::string, int> performer_of;
  if (!fs::exists(manifest)) {
    std::cerr << "digfleet compare: --data " << a.data << ": no manifest.jsonl\n";
    return 1;
  }
  const Status read = read_json_lines(manifest, [&](const json& e) {
    performer_of[e.at("video").get<std::string>()] = e.at("performer").get<int>();
    return true;
  });
  if (!read) {
    std::cerr << "digfleet compare: " << read.error().message << '\n';
    return 1;
  }

  std::vector<bool> right_a, right_b;
  std::vector<int> cluster;
  for (const auto& [video, outcome_a] : *predictions_a) {
    const auto in_b = predictions_b->find(video);
    if (in_b == predictions_b->end()) {
      std::cerr << "digfleet compare: " << a.b << ": no prediction for " << video << " (in " << a.a
                << ")\n";
      return 1;
    }
    if (in_b->second.truth != outcome_a.truth) {
      std::cerr << "digfleet compare: " << video << ": truth " << outcome_a.truth << " in " << a.a
                << " but " << in_b->second.truth << " in " << a.b
                << " (predictions of different datasets?)\n";
      return 1;
    }
    const auto performer = performer_of.find(video);
    if (performer == performer_of.end()) {
      std::cerr << "digfleet compare: --data " << a.data << ": " << video
                << " is not in its manifest\n";
      return 1;
    }
    right_a.push_back(outcome_a.predicted == outcome_a.truth);
    right_b.push_back(in_b->second.predicted == in_b->second.truth);
    cluster.push_back(performer->second);
  }
  if (predictions_b->size() != predictions_a->size()) {
    std::cerr << "digfleet compare: " << a.b << " has " << predictions_b->size() << " clips and "
              << a.a << " " << predictions_a->size() << ": the comparison needs the same clips\n";
    return 1;
  }

  const perception::PairedComparison c = perception::compare_paired(right_a, right_b, cluster);
  std::cout << "clips " << c.clips << ", performers " << c.clusters.size() << "\n"
            << "accuracy A " << percent(c.accuracy_a) << " %, B " << percent(c.accuracy_b)
            << " %, B - A " << percent(c.difference) << " points\n"
            << "standard error " << percent(c.standard_error_clustered)
            << " points clustered by performer, " << percent(c.standard_error_independent)
            << " with the clips independent\n"
            << "both right " << c.both_right << ", only A " << c.only_a_right << ", only B "
            << c.only_b_right << ", both wrong " << c.both_wrong << " (McNemar exact p "
            << c.mcnemar_p << ")\n";
  json performers = json::array();
  for (const auto& p : c.clusters) {
    std::cout << "  performer " << p.cluster << ": " << p.clips << " clips, A "
              << percent(p.accuracy_a) << " %, B " << percent(p.accuracy_b) << " %\n";
    performers.push_back({{"performer", p.cluster},
                          {"clips", p.clips},
                          {"accuracy_a", p.accuracy_a},
                          {"accuracy_b", p.accuracy_b}});
  }
  if (!a.json_out.empty()) {
    const json out = {{"a", a.a},
                      {"b", a.b},
                      {"clips", c.clips},
                      {"accuracy_a", c.accuracy_a},
                      {"accuracy_b", c.accuracy_b},
                      {"difference", c.difference},
                      {"standard_error_clustered", c.standard_error_clustered},
                      {"standard_error_independent", c.standard_error_independent},
                      {"both_right", c.both_right},
                      {"only_a_right", c.only_a_right},
                      {"only_b_right", c.only_b_right},
                      {"both_wrong", c.both_wrong},
                      {"mcnemar_p", c.mcnemar_p},
                      {"performers", performers}};
    std::ofstream file(a.json_out);
    if (!(file << out.dump(2) << '\n')) {
      std::cerr << "digfleet compare: --json " << a.json_out << ": cannot write\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace

Action add_compare_command(CLI::App& app) {
  auto args = std::make_shared<CompareArguments>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Compare two models' predictions on the same clips (eval --predictions), paired");
  cmd->add_option("A", args->a, "Reference predictions (JSON lines of eval --predictions)")
      ->required();
  cmd->add_option("B", args->b, "Candidate predictions on the same clips")->required();
  cmd->add_option("--data", args->data,
                  "The dataset both were evaluated on (its manifest names "
                  "each clip's performer)")
      ->required();
  cmd->add_option("--json", args->json_out, "Write the comparison JSON here");
  return [args] { return run_compare(*args); };
}

}  // namespace digfleet::app

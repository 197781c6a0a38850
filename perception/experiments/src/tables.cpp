#include "tables.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "line_chart.hpp"

namespace digfleet::experiments {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string percent(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100.0 * value);
  return text;
}

std::string fixed(double value, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string markdown() const {
    std::ostringstream s;
    auto line = [&](const std::vector<std::string>& cells) {
      s << '|';
      for (const std::string& cell : cells) s << ' ' << cell << " |";
      s << '\n';
    };
    line(header);
    s << '|';
    for (std::size_t i = 0; i < header.size(); ++i) s << " --- |";
    s << '\n';
    for (const auto& row : rows) line(row);
    return s.str();
  }
};

// The runs of one group in plan order, with their results.
std::vector<std::pair<const RunSpec*, const json*>> group(
    const std::vector<RunSpec>& runs, const std::map<std::string, json>& results,
    const std::string& name) {
  std::vector<std::pair<const RunSpec*, const json*>> out;
  for (const RunSpec& r : runs) {
    const auto found = results.find(r.name);
    if (r.group == name && found != results.end()) out.emplace_back(&r, &found->second);
  }
  return out;
}

std::vector<std::string> metric_cells(const json& r) {
  return {percent(r["accuracy"].get<double>()), fixed(r["dwa"].get<double>(), 3),
          fixed(r["f1_macro"].get<double>(), 3), fixed(r["map"].get<double>(), 3)};
}

// Mean and sample standard deviation.
std::pair<double, double> mean_and_spread(const std::vector<double>& values) {
  double mean = 0;
  for (const double v : values) mean += v;
  mean /= double(values.size());
  double variance = 0;
  for (const double v : values) variance += (v - mean) * (v - mean);
  const double sd = values.size() > 1 ? std::sqrt(variance / double(values.size() - 1)) : 0.0;
  return {mean, sd};
}

double accuracy_of_classes(const json& r, int from, int to) {
  double right = 0, total = 0;
  const json& confusion = r["confusion"];
  for (int c = from; c < to; ++c) {
    for (int k = 0; k < static_cast<int>(confusion[c].size()); ++k) {
      total += confusion[c][k].get<double>();
      if (k == c) right += confusion[c][k].get<double>();
    }
  }
  return total > 0 ? right / total : 0.0;
}

class Writer {
 public:
  Writer(const ExperimentsConfig& c, const std::vector<RunSpec>& runs,
         const std::map<std::string, json>& results)
      : c_(c), runs_(runs), results_(results), dir_(c.out / "tables") {}

  Result<std::vector<fs::path>> write() {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec) return Error{dir_.string() + ": cannot create: " + ec.message()};
    comparison();
    ablation();
    training_size();
    window();
    few_shot();
    robustness();
    json all = json::object();
    for (const auto& [name, r] : results_) all[name] = r;
    if (Status s = text("results.json", all.dump(2) + "\n", c_.out); !s) return s.error();
    std::string index = "# DiG-Fleet experiments\n\nTest crops: " +
                        (c_.test_detector.empty() ? std::string("the generator's boxes (steady)")
                                                  : c_.test_detector.string()) +
                        ".\n\n" + markdown_;
    if (Status s = text("tables.md", index, dir_); !s) return s.error();
    if (!failed_.empty()) return Error{failed_ + ": cannot write"};
    return files_;
  }

 private:
  Status text(const std::string& name, const std::string& content, const fs::path& dir) {
    std::ofstream out(dir / name, std::ios::trunc);
    if (!(out << content)) return Error{(dir / name).string() + ": cannot write"};
    files_.push_back(dir / name);
    return Status::success();
  }
  void table(const std::string& name, const std::string& title, const Table& t,
             const std::string& note = "") {
    const std::string md =
        "## " + title + "\n\n" + t.markdown() + (note.empty() ? "" : "\n" + note + "\n") + "\n";
    markdown_ += md;
    if (!text(name + ".md", md, dir_)) failed_ = (dir_ / (name + ".md")).string();
  }
  void chart(const std::string& name, const std::vector<ChartSeries>& series,
             const ChartOptions& options) {
    if (draw_line_chart(series, options, dir_ / (name + ".png"))) {
      files_.push_back(dir_ / (name + ".png"));
    } else {
      failed_ = (dir_ / (name + ".png")).string();
    }
  }

  void comparison() {
    const auto rows = group(runs_, results_, "comparison");
    if (rows.empty()) return;
    Table t{{"model", "parameters", "success rate", "DWA", "GSS", "F1", "mAP",
             "inference ms (1 core)", "training s"},
            {}};
    std::vector<ChartSeries> by_distance;
    std::set<std::pair<double, double>> bands;
    for (const auto& [spec, r] : rows) {
      auto cells = metric_cells(*r);
      cells.insert(cells.begin() + 2,
                   r->contains("gss") ? fixed((*r)["gss"].get<double>(), 3) : "");
      cells.insert(cells.begin(), std::to_string((*r)["parameters"].get<long long>()));
      cells.insert(cells.begin(), spec->label);
      cells.push_back(fixed((*r)["inference_ms"].get<double>(), 1));
      cells.push_back(fixed((*r)["training_seconds"].get<double>(), 0));
      t.rows.push_back(cells);
      ChartSeries s{spec->label, {}, {}, {}};
      for (const json& b : (*r)["by_distance"]) {
        if (b["clips"].get<int>() == 0) continue;
        bands.insert({b["min"].get<double>(), b["max"].get<double>()});
        s.x.push_back((b["min"].get<double>() + b["max"].get<double>()) / 2);
        s.y.push_back(b["accuracy"].get<double>());
      }
      by_distance.push_back(s);
    }
    const json& first = *rows.front().second;
    table("comparison", "Comparison with the baselines", t,
          first.contains("gss_windows")
              ? "GSS over " + std::to_string(first["gss_windows"].get<int>()) + " windows of " +
                    std::to_string(first["gss_window_frames"].get<int>()) + " frames every " +
                    std::to_string(first["gss_stride_frames"].get<int>()) + " along each test clip."
              : "");
    Table d{{"distance"}, {}};
    for (const auto& [spec, r] : rows) d.header.push_back(spec->label);
    for (const auto& [lo, hi] : bands) {
      std::vector<std::string> row = {fixed(lo, 0) + "-" + fixed(hi, 0) + " m"};
      for (const auto& [spec, r] : rows) {
        std::string cell = "";
        for (const json& b : (*r)["by_distance"]) {
          if (b["min"].get<double>() == lo && b["clips"].get<int>() > 0) {
            cell = percent(b["accuracy"].get<double>()) + " (" +
                   std::to_string(b["clips"].get<int>()) + ")";
          }
        }
        row.push_back(cell);
      }
      d.rows.push_back(row);
    }
    table("distance", "Accuracy against distance (clips in brackets)", d);
    chart("accuracy-vs-distance", by_distance, {"accuracy against distance", "distance (m)"});
  }

  void ablation() {
    const auto rows = group(runs_, results_, "ablation");
    if (rows.empty()) return;
    const auto full = results_.find("compare-dignet");
    // Each row's success rates: the first seed's, then its repeats' (the seeds of repeat_seeds).
    std::map<std::string, std::vector<double>> by_seed;
    if (full != results_.end()) by_seed[kFullDigNet].push_back(full->second["accuracy"]);
    for (const auto& [spec, r] : rows) by_seed[spec->label].push_back((*r)["accuracy"]);
    const auto repeats = group(runs_, results_, "ablation-repeat");
    for (const auto& [spec, r] : repeats) by_seed[spec->label].push_back((*r)["accuracy"]);
    const bool repeated = !repeats.empty();
    Table t{{"variant", "success rate", "DWA", "F1", "mAP", "change in success rate"}, {}};
    if (repeated) {
      for (const char* column : {"seeds", "mean success rate", "standard deviation", "mean change"})
        t.header.push_back(column);
    }
    const double full_mean =
        by_seed.count(kFullDigNet) ? mean_and_spread(by_seed[kFullDigNet]).first : 0.0;
    auto add = [&](const std::string& label, const json& r) {
      auto cells = metric_cells(r);
      cells.insert(cells.begin(), label);
      cells.push_back(full == results_.end()
                          ? ""
                          : fixed(100.0 * (r["accuracy"].get<double>() -
                                           full->second["accuracy"].get<double>()),
                                  1) +
                                " points");
      if (repeated) {
        const auto [mean, sd] = mean_and_spread(by_seed[label]);
        cells.push_back(std::to_string(by_seed[label].size()));
        cells.push_back(percent(mean));
        cells.push_back(fixed(100.0 * sd, 1) + " points");
        cells.push_back(
            by_seed.count(kFullDigNet) ? fixed(100.0 * (mean - full_mean), 1) + " points" : "");
      }
      t.rows.push_back(cells);
    };
    if (full != results_.end()) add(kFullDigNet, full->second);
    for (const auto& [spec, r] : rows) add(spec->label, *r);
    std::string note = "short-window: n = " + std::to_string(c_.short_window_frames) + " frames.";
    if (repeated) {
      note += " The first columns are training seed " + std::to_string(c_.training.seed) +
              "; the mean and standard deviation are over it and repeat_seeds.";
    }
    table("ablation", "Ablations of DiG-Net", t, note);
  }

  void training_size() {
    const auto rows = group(runs_, results_, "training-size");
    if (rows.empty()) return;
    std::map<int, std::vector<double>> by_size;
    for (const auto& [spec, r] : rows)
      by_size[std::stoi(spec->label)].push_back((*r)["accuracy"].get<double>());
    Table t{{"training clips", "subsets", "mean success rate", "standard deviation", "min", "max"},
            {}};
    ChartSeries s{"DiG-Net", {}, {}, {}};
    for (const auto& [size, values] : by_size) {
      const auto [mean, sd] = mean_and_spread(values);
      t.rows.push_back({std::to_string(size), std::to_string(values.size()), percent(mean),
                        fixed(100.0 * sd, 1) + " points",
                        percent(*std::min_element(values.begin(), values.end())),
                        percent(*std::max_element(values.begin(), values.end()))});
      s.x.push_back(size);
      s.y.push_back(mean);
      s.spread.push_back(sd);
    }
    table("training-size", "Accuracy against the number of training clips", t);
    chart("accuracy-vs-training-clips", {s},
          {"accuracy against training clips", "training clips (log)", true});
  }

  void window() {
    const auto rows = group(runs_, results_, "window");
    if (rows.empty()) return;
    Table t{{"window n (frames)", "success rate", "DWA", "F1", "mAP", "inference ms (1 core)"}, {}};
    ChartSeries s{"DiG-Net", {}, {}, {}};
    for (const auto& [spec, r] : rows) {
      auto cells = metric_cells(*r);
      cells.insert(cells.begin(), spec->label);
      cells.push_back(fixed((*r)["inference_ms"].get<double>(), 1));
      t.rows.push_back(cells);
      s.x.push_back(spec->frames);
      s.y.push_back((*r)["accuracy"].get<double>());
    }
    table("window", "Accuracy against the window length n", t);
    chart("accuracy-vs-window", {s}, {"accuracy against window length", "frames n (log)", true});
  }

  void few_shot() {
    const auto rows = group(runs_, results_, "few-shot");
    if (rows.empty()) return;
    const int b = c_.base_classes;
    Table t{{"clips per new gesture", "all 13 gestures", "the " + std::to_string(13 - b) + " new",
             "the " + std::to_string(b) + " base", "fine-tuning clips", "training s"},
            {}};
    ChartSeries all{"all gestures", {}, {}, {}}, fresh{"new gestures", {}, {}, {}},
        base{"base gestures", {}, {}, {}};
    for (const auto& [spec, r] : rows) {
      const double base_accuracy = accuracy_of_classes(*r, 0, b);
      if (spec->label == "base") {
        t.rows.push_back({"none (base model, " + std::to_string(b) + " gestures)", "", "",
                          percent(base_accuracy), std::to_string((*r)["train_clips"].get<int>()),
                          fixed((*r)["training_seconds"].get<double>(), 0)});
        continue;
      }
      const double new_accuracy = accuracy_of_classes(*r, b, 13);
      t.rows.push_back({spec->label, percent((*r)["accuracy"].get<double>()), percent(new_accuracy),
                        percent(base_accuracy), std::to_string((*r)["train_clips"].get<int>()),
                        fixed((*r)["training_seconds"].get<double>(), 0)});
      const double shots = std::stod(spec->label);
      all.x.push_back(shots);
      all.y.push_back((*r)["accuracy"].get<double>());
      fresh.x.push_back(shots);
      fresh.y.push_back(new_accuracy);
      base.x.push_back(shots);
      base.y.push_back(base_accuracy);
    }
    table("few-shot", "Fine-tuning from " + std::to_string(b) + " gestures to 13", t,
          "Each fine-tuning run starts from the base model and sees the given number of clips of "
          "every gesture (new and base alike).");
    chart("few-shot", {all, fresh, base},
          {"fine-tuning to 13 gestures", "clips per new gesture (log)", true});
  }

  void robustness() {
    const auto rows = group(runs_, results_, "comparison");
    const json* dignet = nullptr;
    const json* best = nullptr;
    std::string best_name;
    for (const auto& [spec, r] : rows) {
      if (spec->label == "dignet") {
        dignet = r;
      } else if (!best || (*r)["accuracy"].get<double>() > (*best)["accuracy"].get<double>()) {
        best = r;
        best_name = spec->label;
      }
    }
    if (!dignet) return;
    Table t{{"condition", "level", "clips", "dignet"}, {}};
    if (best) t.header.push_back(best_name + " (best baseline)");
    for (const char* key : {"lighting", "clutter", "degradation", "sensor"}) {
      const std::string field = std::string("by_") + key;
      if (!dignet->contains(field)) continue;
      for (const auto& [level, g] : (*dignet)[field].items()) {
        std::vector<std::string> row = {key, level, std::to_string(g["clips"].get<int>()),
                                        percent(g["accuracy"].get<double>())};
        if (best && best->contains(field) && (*best)[field].contains(level)) {
          row.push_back(percent((*best)[field][level]["accuracy"].get<double>()));
        }
        t.rows.push_back(row);
      }
    }
    table("robustness", "Robustness by condition level", t,
          "Levels are the generator's: lighting by name; clutter and interference, degradation "
          "(blur, fog, rain) and sensor noise at none, mild, moderate and severe.");
  }

  const ExperimentsConfig& c_;
  const std::vector<RunSpec>& runs_;
  const std::map<std::string, json>& results_;
  fs::path dir_;
  std::vector<fs::path> files_;
  std::string markdown_;
  std::string failed_;
};

}  // namespace

Result<std::vector<fs::path>> write_tables(const ExperimentsConfig& config,
                                           const std::vector<RunSpec>& runs,
                                           const std::map<std::string, json>& results) {
  return Writer(config, runs, results).write();
}

}  // namespace digfleet::experiments

#include "digfleet/scenarios/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "digfleet/interpreter/vocabulary.hpp"

namespace digfleet::scenarios {

TokenAlignment align_tokens(const std::vector<int>& expected, const std::vector<int>& recognized) {
  const std::size_t n = expected.size(), m = recognized.size();
  // cost[i][j]: edits to turn expected[0, i) into recognized[0, j).
  std::vector<std::vector<int>> cost(n + 1, std::vector<int>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) cost[i][0] = static_cast<int>(i);
  for (std::size_t j = 0; j <= m; ++j) cost[0][j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const int diagonal = cost[i - 1][j - 1] + (expected[i - 1] == recognized[j - 1] ? 0 : 1);
      cost[i][j] = std::min({diagonal, cost[i - 1][j] + 1, cost[i][j - 1] + 1});
    }
  }
  TokenAlignment out;
  std::size_t i = n, j = m;
  while (i > 0 || j > 0) {
    if (i > 0 && j > 0 &&
        cost[i][j] == cost[i - 1][j - 1] + (expected[i - 1] == recognized[j - 1] ? 0 : 1)) {
      (expected[i - 1] == recognized[j - 1] ? out.matches : out.substitutions)++;
      out.pairs.emplace_back(expected[i - 1], recognized[j - 1]);
      --i;
      --j;
    } else if (i > 0 && cost[i][j] == cost[i - 1][j] + 1) {
      ++out.deletions;
      out.pairs.emplace_back(expected[i - 1], -1);
      --i;
    } else {
      ++out.insertions;
      out.pairs.emplace_back(-1, recognized[j - 1]);
      --j;
    }
  }
  std::reverse(out.pairs.begin(), out.pairs.end());
  return out;
}

double token_accuracy(const TokenAlignment& a) {
  const int n = a.matches + a.substitutions + a.deletions;
  if (n == 0) return a.insertions == 0 ? 1.0 : 0.0;
  return std::max(0.0, static_cast<double>(n - a.errors()) / n);
}

std::vector<std::pair<std::size_t, std::size_t>> matched_indices(const TokenAlignment& a) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t i = 0, j = 0;  // the next expected and recognized tokens
  for (const auto& [x, y] : a.pairs) {
    if (x >= 0 && x == y) out.emplace_back(i, j);
    if (x >= 0) ++i;
    if (y >= 0) ++j;
  }
  return out;
}

bool sequence_correct(const std::vector<int>& expected, const std::vector<int>& recognized) {
  return expected == recognized;
}

CommandMatch match_commands(const std::vector<ExpectedCommand>& expected,
                            const std::vector<IssuedCommand>& issued) {
  CommandMatch out;
  out.expected = static_cast<int>(expected.size());
  std::size_t next = 0;
  for (const IssuedCommand& c : issued) {
    const bool match =
        next < expected.size() && expected[next].action == c.action &&
        (expected[next].robot.empty() ||
         std::find(c.robots.begin(), c.robots.end(), expected[next].robot) != c.robots.end());
    if (match) {
      ++out.matched;
      ++next;
    } else {
      ++out.false_commands;
    }
  }
  return out;
}

namespace {
std::string names(const std::vector<int>& tokens) {
  std::string out = "[";
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    out += (i ? ", " : "") + std::string(interpreter::gesture_name(tokens[i]));
  }
  return out + "]";
}
std::string fixed(double v, int digits = 2) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}
}  // namespace

std::vector<std::string> check_outcome(const ExpectedOutcome& expect, const RunFacts& facts) {
  std::vector<std::string> failed;
  if (!sequence_correct(facts.expected_tokens, facts.recognized_tokens)) {
    failed.push_back("tokens: expected " + names(facts.expected_tokens) + ", recognized " +
                     names(facts.recognized_tokens));
  }
  if (facts.check_commands) {
    const CommandMatch m = match_commands(facts.expected_commands, facts.commands);
    if (m.matched != m.expected || m.false_commands != 0) {
      failed.push_back("commands: " + std::to_string(m.matched) + " of " +
                       std::to_string(m.expected) + " expected commands issued in order, " +
                       std::to_string(m.false_commands) + " unexpected");
    }
    if (expect.max_time_s && !facts.commands.empty() &&
        facts.commands.back().time_s > *expect.max_time_s) {
      failed.push_back("max_time_s: the last command came at " +
                       fixed(facts.commands.back().time_s) + " s, after " +
                       fixed(*expect.max_time_s) + " s");
    }
  }
  for (const ExpectedRobot& r : expect.robots) {
    const auto it = std::find_if(facts.robots.begin(), facts.robots.end(),
                                 [&](const FinalRobot& f) { return f.name == r.name; });
    if (it == facts.robots.end()) {
      failed.push_back("robot '" + r.name + "': not in the run");
      continue;
    }
    if (r.near) {
      const double d = std::hypot(it->pose.x - r.near->x, it->pose.y - r.near->y);
      if (d > r.within_m) {
        failed.push_back("robot '" + r.name + "': ended at (" + fixed(it->pose.x) + ", " +
                         fixed(it->pose.y) + "), " + fixed(d) + " m from (" + fixed(r.near->x) +
                         ", " + fixed(r.near->y) + "), more than " + fixed(r.within_m) + " m");
      }
    }
    if (!r.status.empty() && r.status != it->status) {
      failed.push_back("robot '" + r.name + "': status " + it->status + ", expected " + r.status);
    }
  }
  if (facts.collisions > expect.max_collisions) {
    failed.push_back("collisions: " + std::to_string(facts.collisions) + ", at most " +
                     std::to_string(expect.max_collisions) + " allowed");
  }
  return failed;
}

Evaluation evaluate_runs(const std::vector<RunSummary>& runs,
                         const std::vector<double>& band_edges_m) {
  Evaluation e;
  e.runs = static_cast<int>(runs.size());
  e.confusion.assign(interpreter::kGestureCount, std::vector<int>(interpreter::kGestureCount, 0));
  e.insertions_by_class.assign(interpreter::kGestureCount, 0);
  e.deletions_by_class.assign(interpreter::kGestureCount, 0);
  int correct = 0, expected_commands = 0, matched_commands = 0, completed = 0;
  double token_hits = 0, token_total = 0, null_time = 0, completion = 0, wall = 0, sim = 0;
  struct Tally {
    int sequences = 0, correct = 0;
    double hits = 0, total = 0;
  };
  std::vector<Tally> bands(band_edges_m.size() > 1 ? band_edges_m.size() - 1 : 0);
  std::map<std::string, Tally> conditions;
  for (const RunSummary& r : runs) {
    const TokenAlignment a = align_tokens(r.expected_tokens, r.recognized_tokens);
    for (const auto& [x, y] : a.pairs) {
      if (x >= 0 && y >= 0) ++e.confusion[static_cast<std::size_t>(x)][static_cast<std::size_t>(y)];
      if (x < 0) ++e.insertions_by_class[static_cast<std::size_t>(y)];
      if (y < 0) ++e.deletions_by_class[static_cast<std::size_t>(x)];
    }
    e.substitutions += a.substitutions;
    e.deletions += a.deletions;
    e.insertions += a.insertions;
    e.collisions += r.collisions;
    e.false_commands += r.false_commands;
    expected_commands += r.expected_commands;
    matched_commands += r.matched_commands;
    null_time += r.null_time_s;
    wall += r.wall_time_s;
    sim += r.sim_time_s;
    if (r.success) ++e.successes;
    if (r.completion_time_s) {
      ++completed;
      completion += *r.completion_time_s;
    }
    if (r.expected_tokens.empty()) continue;
    const double n = static_cast<double>(r.expected_tokens.size());
    const double hits = std::max(0.0, n - a.errors());
    ++e.sequences;
    correct += r.sequence_correct ? 1 : 0;
    token_hits += hits;
    token_total += n;
    const auto add = [&](Tally& t) {
      ++t.sequences;
      t.correct += r.sequence_correct ? 1 : 0;
      t.hits += hits;
      t.total += n;
    };
    for (std::size_t b = 0; b < bands.size(); ++b) {
      if (r.distance_m >= band_edges_m[b] && r.distance_m < band_edges_m[b + 1]) add(bands[b]);
    }
    add(conditions[r.condition]);
  }
  e.sequence_accuracy = e.sequences ? static_cast<double>(correct) / e.sequences : 0.0;
  e.token_accuracy = token_total > 0 ? token_hits / token_total : 0.0;
  e.command_success_rate =
      expected_commands ? static_cast<double>(matched_commands) / expected_commands : 1.0;
  e.false_commands_per_hour = null_time > 0 ? e.false_commands / (null_time / 3600.0) : 0.0;
  e.mean_completion_time_s = completed ? completion / completed : 0.0;
  e.wall_time_per_sim_minute_s = sim > 0 ? wall / (sim / 60.0) : 0.0;
  for (std::size_t b = 0; b < bands.size(); ++b) {
    const Tally& t = bands[b];
    e.by_distance.push_back({band_edges_m[b], band_edges_m[b + 1], t.sequences,
                             t.sequences ? static_cast<double>(t.correct) / t.sequences : 0.0,
                             t.total > 0 ? t.hits / t.total : 0.0});
  }
  for (const auto& [name, t] : conditions) {
    e.by_condition.push_back({name, t.sequences,
                              t.sequences ? static_cast<double>(t.correct) / t.sequences : 0.0,
                              t.total > 0 ? t.hits / t.total : 0.0});
  }
  return e;
}

}  // namespace digfleet::scenarios

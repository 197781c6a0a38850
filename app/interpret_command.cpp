// digfleet interpret: runs a grammar on a token list. digfleet grammar check: validates a grammar.

#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "digfleet/interpreter/matcher.hpp"

namespace digfleet::app {
namespace {

using nlohmann::json;

json parameter_json(const interpreter::Parameter& p) {
  if (!p.value.is_number) return p.value.text;
  if (p.value.unit.empty()) return p.value.number;
  return json{{"value", p.value.number}, {"unit", p.value.unit}};
}

struct InterpretArguments {
  std::string grammar;
  std::string tokens;
  std::string times;
  std::string json_out;
};

// Comma-separated items, trimmed; an empty item stays (as "") so that it can be reported.
std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  if (text.empty()) return out;
  std::stringstream in(text + ",");
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    out.push_back(b == std::string::npos ? std::string() : item.substr(b, e - b + 1));
  }
  return out;
}

int run_interpret(const InterpretArguments& a) {
  auto grammar = interpreter::load_compiled_grammar(a.grammar);
  if (!grammar) {
    std::cerr << "digfleet interpret: --grammar " << grammar.error().message << '\n';
    return 1;
  }
  const auto names = split(a.tokens);
  const auto time_texts = split(a.times);
  if (!a.times.empty() && time_texts.size() != names.size()) {
    std::cerr << "digfleet interpret: --times has " << time_texts.size() << " values for "
              << names.size() << " tokens\n";
    return 2;
  }
  interpreter::Matcher matcher(*grammar);
  double previous_time = -std::numeric_limits<double>::infinity();
  json commands = json::array(), events = json::array();
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto id = interpreter::gesture_id(names[i]);
    if (!id) {
      std::cerr << "digfleet interpret: --tokens: unknown gesture '" << names[i] << "' (token "
                << i + 1 << ")\n";
      return 2;
    }
    double t = static_cast<double>(i);  // one token a second unless --times says otherwise
    if (!a.times.empty()) {
      try {
        std::size_t used = 0;
        t = std::stod(time_texts[i], &used);
        if (used != time_texts[i].size() || !std::isfinite(t)) throw std::invalid_argument("bad");
      } catch (const std::exception&) {
        std::cerr << "digfleet interpret: --times: '" << time_texts[i]
                  << "' is not a finite number\n";
        return 2;
      }
      if (t < previous_time) {
        std::cerr << "digfleet interpret: --times must not decrease ('" << time_texts[i]
                  << "' after '" << time_texts[i - 1] << "')\n";
        return 2;
      }
      previous_time = t;
    }
    const auto out = matcher.push({*id, t, t, 1.0});
    for (const auto& c : out.commands) {
      json params = json::object();
      for (const auto& p : c.parameters) params[p.name] = parameter_json(p);
      commands.push_back({{"action", c.action},
                          {"target", interpreter::target_string(c.target)},
                          {"params", params},
                          {"rule", c.rule},
                          {"scale", c.scale},
                          {"time_s", c.time_s}});
    }
    for (const auto& e : out.events) {
      events.push_back({{"kind", std::string(interpreter::event_kind_name(e.kind))},
                        {"time_s", e.time_s},
                        {"message", e.message}});
    }
  }
  const json result = {{"commands", commands}, {"events", events}};
  if (!a.json_out.empty()) {
    std::ofstream out(a.json_out);
    out << result.dump(2) << '\n';
    if (!out) {
      std::cerr << "digfleet interpret: --json " << a.json_out << ": cannot write\n";
      return 1;
    }
  }
  std::cout << result.dump(2) << '\n';
  return 0;
}

}  // namespace

Action add_interpret_command(CLI::App& app) {
  auto args = std::make_shared<InterpretArguments>();
  CLI::App* cmd = app.add_subcommand("interpret", "Run a gesture grammar on a list of tokens");
  cmd->add_option("--grammar", args->grammar, "Grammar file (.gram)")->required();
  cmd->add_option("--tokens", args->tokens,
                  "Comma-separated gesture names, e.g. beckoning,thumbs-up")
      ->required();
  cmd->add_option("--times", args->times,
                  "Comma-separated token times in seconds (default 0, 1, 2, ...)");
  cmd->add_option("--json", args->json_out, "Also write the result to this JSON file");
  return [args] { return run_interpret(*args); };
}

Action add_grammar_command(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("grammar", "Grammar tools");
  cmd->require_subcommand(1);
  CLI::App* check = cmd->add_subcommand(
      "check", "Validate a grammar file: exit 0, or the error with file:line:column");
  check->add_option("FILE", *file, "Grammar file (.gram)")->required();
  return [file] {
    auto grammar = interpreter::load_compiled_grammar(*file);
    if (!grammar) {
      std::cerr << grammar.error().message << '\n';
      return 1;
    }
    std::cout << *file << ": ok, " << (*grammar)->grammar().rules.size() << " rules, "
              << (*grammar)->state_count() << " automaton states\n";
    return 0;
  };
}

}  // namespace digfleet::app

#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include "digfleet/interpreter/grammar.hpp"
#include "digfleet/interpreter/vocabulary.hpp"

namespace digfleet::interpreter {
namespace {

enum class Tok { kIdent, kNumber, kString, kSymbol, kArrow, kNewline, kEnd };

struct Token {
  Tok kind = Tok::kEnd;
  std::string text;
  double number = 0;
  int line = 1, column = 1;
};

// Splits the text into tokens; newlines are tokens outside parentheses (statements are lines).
Result<std::vector<Token>> lex(const std::string& text, const std::string& file) {
  std::vector<Token> tokens;
  int line = 1, column = 1, depth = 0;
  std::size_t i = 0;
  auto error = [&](const std::string& what) {
    return Error{file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + what};
  };
  auto advance = [&](std::size_t n) {
    for (std::size_t k = 0; k < n && i < text.size(); ++k, ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == '#') {
      while (i < text.size() && text[i] != '\n') advance(1);
      continue;
    }
    if (c == '\n') {
      if (depth == 0 && (tokens.empty() || tokens.back().kind != Tok::kNewline)) {
        tokens.push_back({Tok::kNewline, "\\n", 0, line, column});
      }
      advance(1);
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      advance(1);
      continue;
    }
    Token token;
    token.line = line;
    token.column = column;
    if (c == '-' && i + 1 < text.size() && text[i + 1] == '>') {
      token.kind = Tok::kArrow;
      token.text = "->";
      advance(2);
    } else if (std::isdigit(static_cast<unsigned char>(c)) ||
               ((c == '-' || c == '.') && i + 1 < text.size() && std::isdigit(static_cast<unsigned char>(text[i + 1])))) {
      std::size_t j = i + 1;
      while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.')) ++j;
      token.kind = Tok::kNumber;
      token.text = text.substr(i, j - i);
      char* end = nullptr;
      token.number = std::strtod(token.text.c_str(), &end);
      if (end != token.text.c_str() + token.text.size()) return error("malformed number '" + token.text + "'");
      advance(j - i);
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t j = i + 1;
      while (j < text.size()) {
        const char d = text[j];
        if (d == '-' && j + 1 < text.size() && text[j + 1] == '>') break;  // "thumbs-up->"
        if (!(std::isalnum(static_cast<unsigned char>(d)) || d == '_' || d == '-' || d == '/')) break;
        ++j;
      }
      token.kind = Tok::kIdent;
      token.text = text.substr(i, j - i);
      advance(j - i);
    } else if (c == '"') {
      std::size_t j = i + 1;
      while (j < text.size() && text[j] != '"' && text[j] != '\n') ++j;
      if (j >= text.size() || text[j] != '"') return error("unterminated string");
      token.kind = Tok::kString;
      token.text = text.substr(i + 1, j - i - 1);
      advance(j - i + 1);
    } else if (std::string_view("=()|*+?,").find(c) != std::string_view::npos) {
      token.kind = Tok::kSymbol;
      token.text = std::string(1, c);
      if (c == '(') ++depth;
      if (c == ')' && depth > 0) --depth;
      advance(1);
    } else {
      return error(std::string("unexpected character '") + c + "'");
    }
    tokens.push_back(token);
  }
  tokens.push_back({Tok::kNewline, "\\n", 0, line, column});
  tokens.push_back({Tok::kEnd, "end of file", 0, line, column});
  return tokens;
}

class Parser {
 public:
  Parser(std::vector<Token> tokens, std::string file) : tokens_(std::move(tokens)), file_(std::move(file)) {}

  Result<Grammar> parse() {
    Grammar g;
    g.file = file_;
    std::set<std::string> names;
    while (peek().kind != Tok::kEnd) {
      if (peek().kind == Tok::kNewline) {
        take();
        continue;
      }
      const Token head = take();
      if (head.kind != Tok::kIdent) return error(head, "expected a statement, found '" + head.text + "'");
      Status status;
      if (head.text == "grammar") {
        const Token name = take();
        if (name.kind != Tok::kIdent) return error(name, "expected a grammar name");
        g.name = name.text;
      } else if (head.text == "option") {
        status = parse_option(g);
      } else if (head.text == "modifier") {
        status = parse_modifier(g);
      } else {
        auto rule = parse_rule(head);
        if (!rule) return rule.error();
        if (!names.insert(rule->name).second) return error(head, "rule '" + head.text + "' is defined twice");
        g.rules.push_back(std::move(rule).value());
      }
      if (!status) return status.error();
      const Token end = take();
      if (end.kind != Tok::kNewline) return error(end, "expected the end of the line, found '" + end.text + "'");
    }
    if (g.rules.empty()) return Error{file_ + ":1:1: the grammar defines no rules"};
    return g;
  }

 private:
  const Token& peek() const { return tokens_[std::min(next_, tokens_.size() - 1)]; }
  Token take() { return tokens_[std::min(next_++, tokens_.size() - 1)]; }
  bool symbol(const char* s) const { return peek().kind == Tok::kSymbol && peek().text == s; }
  Error error(const Token& at, const std::string& what) const {
    return Error{file_ + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) + ": " + what};
  }
  SourceLocation where(const Token& at) const { return {file_, at.line, at.column}; }

  Result<int> gesture(const Token& t) const {
    if (t.kind != Tok::kIdent) return error(t, "expected a gesture name, found '" + t.text + "'");
    const auto id = gesture_id(t.text);
    if (!id) return error(t, "unknown gesture '" + t.text + "'");
    return *id;
  }

  Status expect_equals() {
    const Token t = take();
    if (t.kind != Tok::kSymbol || t.text != "=") return error(t, "expected '=', found '" + t.text + "'");
    return Status::success();
  }

  Result<Target> parse_target(const Token& t) const {
    if (t.kind == Tok::kString) return Target{TargetKind::kNamed, t.text};
    if (t.kind != Tok::kIdent) return error(t, "expected a target (nearest, all, pointed or a robot name)");
    if (t.text == "nearest") return Target{TargetKind::kNearest, {}};
    if (t.text == "all") return Target{TargetKind::kAll, {}};
    if (t.text == "pointed") return Target{TargetKind::kPointed, {}};
    return Target{TargetKind::kNamed, t.text};
  }

  Status parse_option(Grammar& g) {
    const Token key = take();
    if (key.kind != Tok::kIdent) return error(key, "expected an option name");
    if (Status s = expect_equals(); !s) return s;
    const Token value = take();
    if (key.text == "timeout") {
      if (value.kind != Tok::kNumber || value.number <= 0) return error(value, "timeout must be a positive number of seconds");
      if (peek().kind == Tok::kIdent) {
        const Token unit = take();
        if (unit.text != "s") return error(unit, "timeout is in seconds ('s'), not '" + unit.text + "'");
      }
      g.timeout_s = value.number;
    } else if (key.text == "confirm" || key.text == "cancel" || key.text == "stop") {
      std::optional<int>& slot = key.text == "confirm" ? g.confirm : key.text == "cancel" ? g.cancel : g.stop;
      if (value.kind == Tok::kIdent && value.text == "none") {
        if (key.text == "stop") return error(value, "the stop gesture cannot be disabled: stop must always pre-empt");
        slot.reset();
      } else {
        auto id = gesture(value);
        if (!id) return id.error();
        if (*id == kNullGesture) return error(value, "null is never a token and cannot be the " + key.text + " gesture");
        slot = *id;
      }
    } else if (key.text == "default_target" || key.text == "stop_target") {
      auto target = parse_target(value);
      if (!target) return target.error();
      (key.text == "default_target" ? g.default_target : g.stop_target) = *target;
    } else {
      return error(key, "unknown option '" + key.text + "' (timeout, confirm, cancel, stop, stop_target, default_target)");
    }
    return Status::success();
  }

  Status parse_modifier(Grammar& g) {
    const Token name = take();
    auto id = gesture(name);
    if (!id) return id.error();
    if (Status s = expect_equals(); !s) return s;
    const Token factor = take();
    if (factor.kind != Tok::kNumber || factor.number <= 0) return error(factor, "a modifier's factor must be a positive number");
    g.modifiers[*id] = factor.number;
    return Status::success();
  }

  Result<Rule> parse_rule(const Token& name) {
    Rule rule;
    rule.name = name.text;
    rule.where = where(name);
    if (gesture_id(name.text)) return error(name, "a rule cannot be named after a gesture ('" + name.text + "')");
    if (Status s = expect_equals(); !s) return s.error();
    auto pattern = parse_sequence();
    if (!pattern) return pattern.error();
    rule.pattern = std::move(pattern).value();
    const Token arrow = take();
    if (arrow.kind != Tok::kArrow) return error(arrow, "expected '->' and an action, found '" + arrow.text + "'");
    const Token action = take();
    if (action.kind != Tok::kIdent) return error(action, "expected an action name after '->'");
    rule.action = action.text;
    const Token open = take();
    if (open.kind != Tok::kSymbol || open.text != "(") return error(open, "expected '(' after the action name");
    std::set<std::string> seen;
    while (!symbol(")")) {
      const Token key = take();
      if (key.kind != Tok::kIdent) return error(key, "expected a parameter name, found '" + key.text + "'");
      if (!seen.insert(key.text).second) return error(key, "parameter '" + key.text + "' is given twice");
      if (Status s = expect_equals(); !s) return s.error();
      Parameter p;
      p.name = key.text;
      const Token value = take();
      if (value.kind == Tok::kNumber) {
        p.value.is_number = true;
        p.value.number = value.number;
        if (peek().kind == Tok::kIdent) {
          const Token unit = take();
          static const std::set<std::string> kUnits = {"m", "s", "deg", "m/s", "x"};
          if (!kUnits.count(unit.text)) return error(unit, "unknown unit '" + unit.text + "' (m, s, deg, m/s, x)");
          p.value.unit = unit.text;
        }
      } else if (value.kind == Tok::kIdent || value.kind == Tok::kString) {
        p.value.text = value.text;
      } else {
        return error(value, "expected a value for parameter '" + key.text + "'");
      }
      rule.parameters.push_back(p);
      if (symbol(",")) {
        take();
      } else if (!symbol(")")) {
        return error(peek(), "expected ',' or ')' in the parameter list");
      }
    }
    take();  // ')'
    if (peek().kind == Tok::kIdent && peek().text == "to") {
      take();
      auto target = parse_target(take());
      if (!target) return target.error();
      rule.target = *target;
    }
    return rule;
  }

  // sequence := term+ ; stops at '->', ')', '|' or the end of the line.
  Result<PatternNode> parse_sequence() {
    PatternNode seq;
    seq.kind = PatternNode::Kind::kSequence;
    seq.where = where(peek());
    while (peek().kind == Tok::kIdent || symbol("(")) {
      auto term = parse_term();
      if (!term) return term.error();
      seq.children.push_back(std::move(term).value());
    }
    if (seq.children.empty()) return error(peek(), "expected a gesture or '(' in the pattern, found '" + peek().text + "'");
    return seq;
  }

  Result<PatternNode> parse_term() {
    const Token start = peek();
    PatternNode atom;
    if (symbol("(")) {
      if (++depth_ > kMaxNesting) return error(start, "parentheses nested deeper than " + std::to_string(kMaxNesting));
      take();
      atom.kind = PatternNode::Kind::kAlternatives;
      atom.where = where(start);
      while (true) {
        auto alt = parse_sequence();
        if (!alt) return alt.error();
        atom.children.push_back(std::move(alt).value());
        if (symbol("|")) {
          take();
          continue;
        }
        const Token close = take();
        if (close.kind != Tok::kSymbol || close.text != ")") {
          return error(close, "expected '|' or ')', found '" + close.text + "' (the '(' at line " +
                                  std::to_string(start.line) + ", column " + std::to_string(start.column) +
                                  " is not closed)");
        }
        --depth_;
        break;
      }
    } else {
      const Token name = take();
      auto id = gesture(name);
      if (!id) return id.error();
      atom.kind = PatternNode::Kind::kGesture;
      atom.gesture = *id;
      atom.where = where(name);
    }
    while (symbol("*") || symbol("+") || symbol("?")) {
      const Token op = take();
      PatternNode repeat;
      repeat.kind = PatternNode::Kind::kRepeat;
      repeat.where = where(op);
      repeat.min_count = op.text == "+" ? 1 : 0;
      repeat.unbounded = op.text != "?";
      repeat.children.push_back(std::move(atom));
      atom = std::move(repeat);
    }
    return atom;
  }

  std::vector<Token> tokens_;
  std::string file_;
  std::size_t next_ = 0;
  int depth_ = 0;
  static constexpr int kMaxNesting = 32;
};

}  // namespace

std::string target_string(const Target& target) {
  switch (target.kind) {
    case TargetKind::kDefault: return "default";
    case TargetKind::kNearest: return "nearest";
    case TargetKind::kAll: return "all";
    case TargetKind::kPointed: return "pointed";
    case TargetKind::kNamed: return target.name;
  }
  return "default";
}

Result<Grammar> parse_grammar(const std::string& text, const std::string& file) {
  auto tokens = lex(text, file);
  if (!tokens) return tokens.error();
  return Parser(std::move(tokens).value(), file).parse();
}

Result<Grammar> load_grammar(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Error{path.string() + ": is a folder, not a grammar file"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open grammar file"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_grammar(text.str(), path.string());
}

}  // namespace digfleet::interpreter

#include "manifest/pattern.h"

#include <fmt/format.h>

#include <bitset>
#include <map>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace relight::manifest::detail {
namespace {

using Set = std::bitset<256>;

// The parsed pattern.
struct Ast {
  enum Kind { set, cat, alt, star, plus, quest, bol, eol, look } kind = cat;
  Set chars;
  bool negative = false;  // look: (?! rather than (?=
  std::vector<Ast> kids;
};

// One instruction of a program. `byte` consumes a character of `chars`; `split` continues at
// both x and y; `jmp` at x; `bol`/`eol` assert the text's ends; `look` asserts that program
// `sub` matches (or, negative, does not) at the current position; `match` accepts.
struct Inst {
  enum Op { byte, split, jmp, bol, eol, look, match } op = match;
  Set chars;
  int x = 0, y = 0, sub = 0;
  bool negative = false;
};
using Code = std::vector<Inst>;

class Parser {
 public:
  explicit Parser(const std::string& src) : s_(src) {}

  Ast parse() {
    Ast a = alternation();
    if (i_ != s_.size()) unsupported("an unbalanced ')'");
    return a;
  }

 private:
  [[noreturn]] void unsupported(const std::string& what) const {
    throw std::logic_error(
        fmt::format("schema pattern {}: {} at offset {} is not supported by the linear matcher "
                    "(src/manifest/pattern.h lists the subset)",
                    s_, what, i_));
  }
  bool more() const { return i_ < s_.size(); }
  char peek() const { return s_[i_]; }

  Ast alternation() {
    Ast first = sequence();
    if (!more() || peek() != '|') return first;
    Ast a;
    a.kind = Ast::alt;
    a.kids.push_back(std::move(first));
    while (more() && peek() == '|') {
      ++i_;
      a.kids.push_back(sequence());
    }
    return a;
  }

  Ast sequence() {
    Ast a;
    a.kind = Ast::cat;
    while (more() && peek() != '|' && peek() != ')') a.kids.push_back(quantified());
    return a;
  }

  Ast quantified() {
    Ast atom_ast = atom();
    while (more() && (peek() == '*' || peek() == '+' || peek() == '?')) {
      if (atom_ast.kind == Ast::bol || atom_ast.kind == Ast::eol || atom_ast.kind == Ast::look)
        unsupported("a quantified assertion");
      Ast q;
      q.kind = peek() == '*' ? Ast::star : peek() == '+' ? Ast::plus : Ast::quest;
      ++i_;
      if (more() && peek() == '?') unsupported("a lazy quantifier");
      q.kids.push_back(std::move(atom_ast));
      atom_ast = std::move(q);
    }
    if (more() && peek() == '{') unsupported("counted repetition {m,n}");
    return atom_ast;
  }

  Ast atom() {
    char c = peek();
    Ast a;
    a.kind = Ast::set;
    if (c == '(') {
      ++i_;
      Ast group;
      if (s_.compare(i_, 2, "?:") == 0) {
        i_ += 2;
        group = alternation();
      } else if (s_.compare(i_, 2, "?!") == 0 || s_.compare(i_, 2, "?=") == 0) {
        bool negative = s_[i_ + 1] == '!';
        i_ += 2;
        group.kind = Ast::look;
        group.negative = negative;
        group.kids.push_back(alternation());
      } else if (more() && peek() == '?') {
        unsupported("a group of the form (?...");
      } else {
        group = alternation();
      }
      if (!more() || peek() != ')') unsupported("an unclosed '('");
      ++i_;
      return group;
    }
    ++i_;
    switch (c) {
      case '^':
        a.kind = Ast::bol;
        return a;
      case '$':
        a.kind = Ast::eol;
        return a;
      case '.':
        a.chars.set();
        a.chars.reset('\n');
        return a;
      case '[':
        a.chars = bracket();
        return a;
      case '\\':
        a.chars = escape();
        return a;
      case '*':
      case '+':
      case '?':
      case '{':
      case ')':
        --i_;
        unsupported(fmt::format("a '{}' with nothing to repeat", c));
      default:
        a.chars.set(static_cast<unsigned char>(c));
        return a;
    }
  }

  Set escape() {
    if (!more()) unsupported("a '\\' at the end");
    char c = s_[i_++];
    Set out;
    auto range = [&](char lo, char hi) {
      for (int k = lo; k <= hi; ++k) out.set(static_cast<unsigned char>(k));
    };
    switch (c) {
      case 'd':
        range('0', '9');
        return out;
      case 'w':
        range('0', '9');
        range('a', 'z');
        range('A', 'Z');
        out.set('_');
        return out;
      case 's':
        for (char k : std::string(" \t\n\r\f\v")) out.set(static_cast<unsigned char>(k));
        return out;
      case 'n':
        out.set('\n');
        return out;
      case 't':
        out.set('\t');
        return out;
      default:
        if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) {
          --i_;
          unsupported(fmt::format("the escape '\\{}'", c));
        }
        out.set(static_cast<unsigned char>(c));
        return out;
    }
  }

  Set bracket() {
    Set out;
    bool negate = more() && peek() == '^';
    if (negate) ++i_;
    bool first = true;
    while (true) {
      if (!more()) unsupported("an unclosed '['");
      char c = s_[i_];
      if (c == ']' && !first) {
        ++i_;
        break;
      }
      first = false;
      Set one;
      unsigned char lo = 0;
      bool single = true;
      if (c == '\\') {
        ++i_;
        one = escape();
        single = one.count() == 1;
        if (single)
          while (!one.test(lo)) ++lo;
      } else {
        ++i_;
        lo = static_cast<unsigned char>(c);
        one.set(lo);
      }
      if (single && i_ + 1 < s_.size() && s_[i_] == '-' && s_[i_ + 1] != ']') {
        ++i_;
        unsigned char hi = static_cast<unsigned char>(s_[i_++]);
        if (hi == '\\') unsupported("an escaped range end");
        if (hi < lo) unsupported("a reversed range");
        for (int k = lo; k <= hi; ++k) one.set(static_cast<std::size_t>(k));
      }
      out |= one;
    }
    if (negate) out.flip();
    return out;
  }

  const std::string& s_;
  std::size_t i_ = 0;
};

}  // namespace

struct Pattern::Program {
  std::string source;
  std::vector<Code> codes;  // codes[0] is the pattern; the others are its lookaheads

  int compile(const Ast& a) {
    codes.emplace_back();
    int id = static_cast<int>(codes.size()) - 1;
    Code code;
    emit(a, code);
    code.push_back(Inst{});  // match
    codes[static_cast<std::size_t>(id)] = std::move(code);
    return id;
  }

  void emit(const Ast& a, Code& c) {
    auto here = [&] { return static_cast<int>(c.size()); };
    auto push = [&](Inst::Op op) {
      Inst in;
      in.op = op;
      c.push_back(in);
      return here() - 1;
    };
    switch (a.kind) {
      case Ast::set: {
        int at = push(Inst::byte);
        c[static_cast<std::size_t>(at)].chars = a.chars;
        return;
      }
      case Ast::cat:
        for (const auto& k : a.kids) emit(k, c);
        return;
      case Ast::alt: {
        std::vector<int> jumps;
        for (std::size_t k = 0; k < a.kids.size(); ++k) {
          bool last = k + 1 == a.kids.size();
          int split = last ? -1 : push(Inst::split);
          if (split >= 0) c[static_cast<std::size_t>(split)].x = here();
          emit(a.kids[k], c);
          if (!last) jumps.push_back(push(Inst::jmp));
          if (split >= 0) c[static_cast<std::size_t>(split)].y = here();
        }
        for (int j : jumps) c[static_cast<std::size_t>(j)].x = here();
        return;
      }
      case Ast::star: {
        int split = push(Inst::split);
        c[static_cast<std::size_t>(split)].x = here();
        emit(a.kids[0], c);
        int back = push(Inst::jmp);
        c[static_cast<std::size_t>(back)].x = split;
        c[static_cast<std::size_t>(split)].y = here();
        return;
      }
      case Ast::plus: {
        int start = here();
        emit(a.kids[0], c);
        int split = push(Inst::split);
        c[static_cast<std::size_t>(split)].x = start;
        c[static_cast<std::size_t>(split)].y = here();
        return;
      }
      case Ast::quest: {
        int split = push(Inst::split);
        c[static_cast<std::size_t>(split)].x = here();
        emit(a.kids[0], c);
        c[static_cast<std::size_t>(split)].y = here();
        return;
      }
      case Ast::bol:
        push(Inst::bol);
        return;
      case Ast::eol:
        push(Inst::eol);
        return;
      case Ast::look: {
        int sub = compile(a.kids[0]);  // may grow `codes`, never `c`
        int at = push(Inst::look);
        c[static_cast<std::size_t>(at)].sub = sub;
        c[static_cast<std::size_t>(at)].negative = a.negative;
        return;
      }
    }
  }

  // Lookahead results per (program, position): each is computed once.
  struct Memo {
    std::map<std::pair<int, std::size_t>, bool> known;
  };

  // True when program `id` matches a prefix of text[pos..] (unanchored: `search` also tries
  // every later start, for the top-level program).
  bool run(int id, std::string_view text, std::size_t pos, bool search, Memo& memo) const {
    const Code& code = codes[static_cast<std::size_t>(id)];
    std::vector<int> current, next, stack;
    std::vector<std::size_t> seen(code.size(), static_cast<std::size_t>(-1));
    bool matched = false;
    // Follows every epsilon edge from `pc` at position `at` (an explicit stack, no recursion),
    // adding the byte-consuming instructions reached to `list`.
    auto add = [&](std::vector<int>& list, int start, std::size_t at) {
      stack.assign(1, start);
      while (!stack.empty()) {
        int pc = stack.back();
        stack.pop_back();
        auto& mark = seen[static_cast<std::size_t>(pc)];
        if (mark == at) continue;
        mark = at;
        const Inst& in = code[static_cast<std::size_t>(pc)];
        switch (in.op) {
          case Inst::byte:
            list.push_back(pc);
            break;
          case Inst::match:
            matched = true;
            break;
          case Inst::jmp:
            stack.push_back(in.x);
            break;
          case Inst::split:
            stack.push_back(in.y);
            stack.push_back(in.x);
            break;
          case Inst::bol:
            if (at == 0) stack.push_back(pc + 1);
            break;
          case Inst::eol:
            if (at == text.size()) stack.push_back(pc + 1);
            break;
          case Inst::look: {
            auto key = std::make_pair(in.sub, at);
            auto it = memo.known.find(key);
            bool found = it != memo.known.end()
                             ? it->second
                             : (memo.known[key] = run(in.sub, text, at, false, memo));
            if (found != in.negative) stack.push_back(pc + 1);
            break;
          }
        }
      }
    };
    for (std::size_t at = pos;; ++at) {
      if (at == pos || search) add(current, 0, at);
      if (matched) return true;
      if (at == text.size()) return false;
      if (current.empty() && !search) return false;
      unsigned char ch = static_cast<unsigned char>(text[at]);
      next.clear();
      for (int pc : current) {
        const Inst& in = code[static_cast<std::size_t>(pc)];
        if (in.chars.test(ch)) add(next, pc + 1, at + 1);
      }
      std::swap(current, next);
      if (matched) return true;
    }
  }
};

Pattern::Pattern(const std::string& source) : program_(std::make_unique<Program>()) {
  program_->source = source;
  Ast ast = Parser(source).parse();
  program_->compile(ast);
}

Pattern::~Pattern() = default;
Pattern::Pattern(Pattern&&) noexcept = default;
Pattern& Pattern::operator=(Pattern&&) noexcept = default;

bool Pattern::search(std::string_view text) const {
  Program::Memo memo;
  return program_->run(0, text, 0, true, memo);
}

const std::string& Pattern::source() const { return program_->source; }

const Pattern& cached_pattern(const std::string& source) {
  static std::mutex mutex;
  static std::map<std::string, Pattern> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(source);
  if (it == cache.end()) it = cache.emplace(source, Pattern(source)).first;
  return it->second;
}

}  // namespace relight::manifest::detail
